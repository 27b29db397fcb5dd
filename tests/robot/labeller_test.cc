// Tests of robot/washing/labeller (issue 10).
#include "robot/washing/labeller.h"
