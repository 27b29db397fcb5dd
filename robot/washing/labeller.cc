#include "robot/washing/labeller.h"
