# Bullet world, quadrotor rigid bodies, rotors and motors, PD autopilot, disturbances.
# Bullet stays PRIVATE: no public header of sim/ includes it.
skein_library(sim
  PUBLIC_DEPS Eigen3::Eigen skein::geometry
  PRIVATE_DEPS PkgConfig::SKEIN_BT)
