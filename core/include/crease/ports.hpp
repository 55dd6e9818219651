#pragma once
// Typed ports. Each port type has a tag and a readable name, so the blackboard can check types
// without RTTI across shared libraries (Boost.DLL: no dynamic_cast across libraries) and error
// messages never show mangled names.
#include <crease/types.hpp>
#include <string>

namespace crease {

enum class PortType {
  cloud,
  plane,
  scalar_field,
  point_mask,
  normal_field,
  map2d,
  polygon,
  graph,
  splines,
  pose_list,
  grasp,
  scalar,
  joint_trajectory,
  report,
  transform,
  surface_moments,
  scene,
};

const char* port_type_name(PortType t);
/// Parses a name produced by port_type_name; throws Error on an unknown name.
PortType port_type_from_name(const std::string& name);

template <class T>
struct PortTraits;  // undefined for non-port types: a compile error names the type
#define CREASE_PORT_TYPE(CppType, Tag) \
  template <>                          \
  struct PortTraits<CppType> {         \
    static constexpr PortType type = PortType::Tag; \
  };
CREASE_PORT_TYPE(Cloud, cloud)
CREASE_PORT_TYPE(Plane, plane)
CREASE_PORT_TYPE(ScalarField, scalar_field)
CREASE_PORT_TYPE(PointMask, point_mask)
CREASE_PORT_TYPE(NormalField, normal_field)
CREASE_PORT_TYPE(Map2D, map2d)
CREASE_PORT_TYPE(Polygon, polygon)
CREASE_PORT_TYPE(Graph, graph)
CREASE_PORT_TYPE(SplineSet, splines)
CREASE_PORT_TYPE(PoseList, pose_list)
CREASE_PORT_TYPE(GraspPose, grasp)
CREASE_PORT_TYPE(Scalar, scalar)
CREASE_PORT_TYPE(JointTrajectory, joint_trajectory)
CREASE_PORT_TYPE(Report, report)
CREASE_PORT_TYPE(Transform, transform)
CREASE_PORT_TYPE(SurfaceMoments, surface_moments)
CREASE_PORT_TYPE(SceneRef, scene)
#undef CREASE_PORT_TYPE

/// A declared input or output of a plugin.
struct PortSpec {
  std::string name;
  PortType type = PortType::cloud;
  std::string doc;
  bool optional = false;  // inputs only: may stay unconnected
};

template <class T>
PortSpec port(std::string name, std::string doc, bool optional = false) {
  return PortSpec{std::move(name), PortTraits<T>::type, std::move(doc), optional};
}

}  // namespace crease
