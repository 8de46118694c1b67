#pragma once
// Moved to the layout module (tourgen/layout/clearance.h); this forwarding header goes
// once observer.h includes that one.
#include "tourgen/layout/clearance.h"
