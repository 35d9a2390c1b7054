// Row computations shared between the row table (analysis_rows.cpp) and their own files.
#pragma once

#include "hil/reproduce/rows.hpp"

namespace hil::reproduce {

Row dual_tilt_row(const Context& c);  // seed 003 eq. 6 on a sweep (seed003_rows.cpp)
Row energy_row(const Context& c);     // seed 003 Sec. IV energy (seed003_rows.cpp)

}  // namespace hil::reproduce
