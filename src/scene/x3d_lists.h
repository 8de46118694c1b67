#pragma once
// Internal: the numbers of an X3D list attribute ("1 2, 3"), blanks or commas between them,
// read by the X3D front end's files (x3d_field_values.cpp defines them).
#include <string>
#include <vector>

namespace tourgen::x3d {

/// The finite numbers of `text`; false when one is not a finite number.
bool finiteNumbers(const std::string& text, std::vector<double>& out);

/// The whole numbers of `text` from -2147483648 to 2147483647 (Coin keeps 32 bits of an
/// index); false when one is not such a number.
bool wholeNumbers(const std::string& text, std::vector<long long>& out);

}  // namespace tourgen::x3d
