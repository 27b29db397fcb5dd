#include "robot/washing/recovery.h"
