// omniplan vehicle VEHICLE.json: the derived matrices, det A and the static margin.
#include <iomanip>
#include <iostream>

#include "commands.hpp"
#include "omniplan/constraints/static_condition.hpp"
#include "omniplan/dynamics/json_fields.hpp"
#include "omniplan/dynamics/vehicle_io.hpp"

namespace omniplan::cli {
namespace {

struct VehicleOptions {
  std::string file;
  bool json = false;
};

void printMatrix(const char* name, const Mat3& m) {
  std::cout << name << " =\n";
  for (int i = 0; i < 3; ++i) {
    std::cout << "  ";
    for (int j = 0; j < 3; ++j) std::cout << std::setw(15) << m(i, j);
    std::cout << "\n";
  }
}

void printVector(const char* name, const Vec3& v) {
  std::cout << name << " = [" << v(0) << ", " << v(1) << ", " << v(2) << "]\n";
}

int runVehicle(const VehicleOptions& o) {
  const Vehicle vehicle = loadVehicle(o.file);
  const StaticCondition rest(vehicle, 0.0);
  namespace jf = json_fields;
  if (o.json) {
    nlohmann::json j = {{"name", vehicle.params().name},
                        {"det_A", vehicle.supportDeterminant()},
                        {"A", jf::toJson(vehicle.supportMatrix())},
                        {"Sigma", jf::toJson(vehicle.sigma())},
                        {"K", jf::toJson(vehicle.kinetic())},
                        {"Av", jf::toJson(vehicle.Av())},
                        {"Bv", jf::toJson(vehicle.Bv())},
                        {"Cv", jf::toJson(vehicle.Cv())},
                        {"AN", jf::toJson(vehicle.AN())},
                        {"BN", jf::toJson(vehicle.BN())},
                        {"CN", jf::toJson(vehicle.CN())},
                        {"DN", jf::toJson(vehicle.DN())},
                        {"static_reactions", jf::toJson(rest.reactions())},
                        {"static_margin", rest.minValue()},
                        {"statically_stable", rest.holds()}};
    std::cout << j.dump(2) << "\n";
    return kOk;
  }
  std::cout << std::setprecision(8);
  std::cout << "vehicle " << vehicle.params().name << "\n";
  std::cout << "det A = " << vehicle.supportDeterminant() << " m^2\n";
  printMatrix("A (support)", vehicle.supportMatrix());
  printMatrix("Sigma (chi_dot = Sigma v)", vehicle.sigma());
  printMatrix("K (kinetic)", vehicle.kinetic());
  printMatrix("A^v", vehicle.Av());
  printMatrix("B^v", vehicle.Bv());
  printMatrix("C^v", vehicle.Cv());
  printMatrix("A^N", vehicle.AN());
  printMatrix("B^N", vehicle.BN());
  printMatrix("C^N", vehicle.CN());
  printVector("D^N", vehicle.DN());
  printVector("static reactions D^N g [N]", rest.reactions());
  std::cout << "static margin min_i d_i g = " << rest.minValue() << " N"
            << (rest.holds() ? "" : "  (centre of mass outside the support triangle!)") << "\n";
  return kOk;
}

}  // namespace

void addVehicleCommand(CLI::App& app, Runner& run) {
  auto opts = std::make_shared<VehicleOptions>();
  CLI::App* sub =
      app.add_subcommand("vehicle", "Derived matrices, det A and static margin of a vehicle");
  sub->add_option("VEHICLE", opts->file, "vehicle JSON file")->required();
  sub->add_flag("--json", opts->json, "print one JSON object");
  sub->callback([opts, &run] { run = [opts] { return runVehicle(*opts); }; });
}

}  // namespace omniplan::cli
