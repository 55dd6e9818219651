crease_add_plugin(NAME grasp_judge KIND judge SOURCES grasp_judge.cpp LIBRARIES crease_sim)
