#include "morpheus/model/aero.hpp"

#include "morpheus/io/yaml_reader.hpp"
#include "morpheus/model/vehicle.hpp"

namespace morpheus {

std::vector<KeySpec> dragKeys(const DragParams& d) {
  using namespace schema;
  return {
      vector("drag.linear", "[3] numbers", 0.0, 1e4, "N/(m/s)", vectorText(d.linear_B.data(), 3),
             "per body axis: f_i = -(linear_i + quadratic_i |v_i|) v_i on the air-relative velocity v_rel_B = "
             "R_WB^T (v_W - wind_W) (docs/wind.md; zero: no body drag)"),
      vector("drag.quadratic", "[3] numbers", 0.0, 1e4, "N/(m/s)^2", vectorText(d.quadratic_B.data(), 3),
             "per body axis, 1/2 rho C_d A_i (docs/wind.md gives a box estimate for the MorphEUS body)"),
      vector("drag.centre_of_pressure", "[3] numbers", -10.0, 10.0, "m", vectorText(d.p_BCp.data(), 3),
             "p_BCp in B, where the drag force acts (its moment p_BCp x f about the centre of mass)"),
  };
}

void applyDragYaml(MapReader& r, DragParams& d) {
  r.ranged("linear", d.linear_B, vehicleKey("drag.linear"));
  r.ranged("quadratic", d.quadratic_B, vehicleKey("drag.quadratic"));
  r.ranged("centre_of_pressure", d.p_BCp, vehicleKey("drag.centre_of_pressure"));
}

}  // namespace morpheus
