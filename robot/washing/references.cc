#include "robot/washing/references.h"
