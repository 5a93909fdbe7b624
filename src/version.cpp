#include "real/real.hpp"

namespace real {

const char* versionString() { return REAL_VERSION_STRING; }

}  // namespace real
