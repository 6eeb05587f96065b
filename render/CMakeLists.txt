# OSMesa offscreen context, scene drawing from a SceneSnapshot, cameras, video and PNG.
# Never links Bullet or a solver. Sources define GL_GLEXT_PROTOTYPES before including GL headers;
# libOSMesa exports the GL entry points itself, so only OSMesa is linked, never libGL.
skein_library(render
  PUBLIC_DEPS Eigen3::Eigen skein::geometry
  PRIVATE_DEPS PkgConfig::SKEIN_OSMESA PNG::PNG)
