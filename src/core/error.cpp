#include "core/error.hpp"

namespace caldera {

InputError::~InputError() = default;
NumericalError::~NumericalError() = default;

}  // namespace caldera
