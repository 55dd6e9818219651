# benchmark tools
