// Registration<3>: the 3D instantiation (definitions in registration_impl.hpp).
#include "registration_impl.hpp"

namespace sextant::icp {

template class Registration<3>;

}  // namespace sextant::icp
