# Tests of toy2d are registered here.
