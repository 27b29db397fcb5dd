#include "robot/washing/dirt_detector.h"
