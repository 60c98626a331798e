// Links against an installed omniplan and prints the static reactions of a vehicle file.
#include <cstdio>
#include <omniplan/dynamics/model.hpp>
#include <omniplan/dynamics/vehicle_io.hpp>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const omniplan::Vehicle vehicle = omniplan::loadVehicle(argv[1]);
  const omniplan::Vec3 N = omniplan::reactions(vehicle, omniplan::Vec3::Zero(), omniplan::Vec3::Zero());
  std::printf("%.6f %.6f %.6f\n", N(0), N(1), N(2));
  return N.sum() > 0 ? 0 : 1;
}
