// Whole-file reads for the text formats: io::readWholeFile (plain, gzip or
// bzip2, detected from the content) now lives with the line reader in
// line_source.h; this header stays for the callers that include it.
#pragma once

#include "omnimapper/io/line_source.h"
