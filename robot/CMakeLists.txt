# robot (issue 5) lands here.
