#pragma once
// The protocol of the stages' Parameters structs: each field is defined once, with its default,
// in its stage's header; the struct's static describe(v) calls
//   v(key, &Struct::field, lo, hi, open_lo)
// for every field, with the range the field accepts ([lo, hi], or (lo, hi] when open_lo; bools
// ignore the range). The YAML schema (medskel::config) and the tools' options are built from
// describe(), so a key, a default and a range exist in one place.
#include <limits>

namespace medskel {

constexpr double kUnbounded = std::numeric_limits<double>::infinity();

}  // namespace medskel
