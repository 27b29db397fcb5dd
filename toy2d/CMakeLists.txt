# toy2d (issue 4) lands here.
