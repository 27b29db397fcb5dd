// Tests of robot/washing/references (issue 11).
#include "robot/washing/references.h"
