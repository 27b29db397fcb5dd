// Tests of robot/washing/recovery (issue 11).
#include "robot/washing/recovery.h"
