// Tests of the simulated person (robot/sim/person.h).
#include "robot/sim/person.h"
