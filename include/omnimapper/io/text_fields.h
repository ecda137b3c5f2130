// The text-field helpers under their io names (they live in
// core/base/text_fields.h, the one implementation).
#pragma once

#include "omnimapper/core/base/text_fields.h"

namespace omnimapper::io {

using core::joinNames;
using core::splitBlankFields;
using core::splitCommaFields;
using core::splitList;
using core::trimBlanks;

}  // namespace omnimapper::io
