// The board's console: a fw::TextLine, written to semihosting with a newline.
#pragma once

#include "arcpilot/fw/text_line.hpp"

namespace arcpilot::target {

void emit(fw::TextLine& line);

}  // namespace arcpilot::target
