#include "robot/washing/wash_controller.h"
