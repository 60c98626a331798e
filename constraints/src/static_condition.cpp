#include "omniplan/constraints/static_condition.hpp"

namespace omniplan {

StaticCondition::StaticCondition(const Vehicle& vehicle, double margin)
    : reactions_(vehicle.staticReactions()), margin_(margin) {}

}  // namespace omniplan
