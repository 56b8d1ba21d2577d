"""The ROS replica of chapter 5: turtlesim and the controller node (``turtlesim``), and the chapter-4 laws
in the same loop (``turtlesim_tv``)."""
