#include "robot/washing/preprocess.h"
