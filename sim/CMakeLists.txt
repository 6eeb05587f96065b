# Bullet world, quadrotor rigid bodies, rotors and motors, PD autopilot, disturbances.
# Bullet stays PRIVATE: no public header of sim/ includes it (bullet-float64 brings
# -DBT_USE_DOUBLE_PRECISION to every translation unit that includes Bullet, i.e. only sim/*.cc).
# sim/ uses no geometry/ header today, so it does not link skein::geometry (add it back when it does).
skein_library(sim
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS PkgConfig::SKEIN_BT
  PRIVATE_HEADERS errors.h)
