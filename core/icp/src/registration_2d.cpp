// Registration<2>: the 2D instantiation (definitions in registration_impl.hpp).
#include "registration_impl.hpp"

namespace sextant::icp {

template class Registration<2>;

}  // namespace sextant::icp
