// The camera image of the dish: a top view along the dish's -z axis (the head camera
// looking down at the held dish), dish frame x to the right, y up, rendered from the
// scene geometry with OpenCV (MuJoCo's offscreen renderer needs a GL context, and this
// machine has no display and no /dev/dri). Dirt is drawn as brown patches, wetted
// cells get a blue tint, the sink is the dark background, as in the seed's figure.
#pragma once

#include "robot/pr2_driver.h"
#include "robot/sim/dish_surface.h"

namespace assistopt::robot::sim {

// size x size pixels; the dish's bounding rectangle fills 85% of the image.
RgbImage RenderTopView(const DishSurface& surface, int size = 160);

}  // namespace assistopt::robot::sim
