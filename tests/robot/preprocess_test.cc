// Tests of robot/washing/preprocess (issue 10).
#include "robot/washing/preprocess.h"
