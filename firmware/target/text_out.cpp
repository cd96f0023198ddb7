#include "text_out.hpp"

#include "arcpilot/hal/mps2/semihost.hpp"

namespace arcpilot::target {

void emit(fw::TextLine& line) { hal::mps2::semihost_write(line.terminated()); }

}  // namespace arcpilot::target
