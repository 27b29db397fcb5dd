#include "robot/washing/collect.h"
