// Tests of robot/washing/collect (issue 10).
#include "robot/washing/collect.h"
