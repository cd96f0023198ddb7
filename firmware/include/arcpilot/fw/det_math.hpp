// Float trigonometry built from IEEE-754 +, -, *, / and sqrt only, so that the host
// and the Cortex-M4F compute the same bits (both build with -ffp-contract=off).
// The libraries' sinf/cosf/atan2f (glibc, newlib) may differ in the last bit, and
// the image must fly the host's commands bit for bit (docs/TARGET.md). Accuracy:
// a few float ulps for the arguments the firmware uses (|x| < 1e4 for sin/cos).
// No tables, no loops beyond fixed polynomial degrees, no errno.
#pragma once

namespace arcpilot::fw::det {

float sin(float x);
float cos(float x);
float tan(float x);  // sin / cos
float atan(float t);
float atan2(float y, float x);  // (-pi, pi]; atan2(0, 0) = 0
float asin(float x);            // x clamped to [-1, 1]

}  // namespace arcpilot::fw::det
