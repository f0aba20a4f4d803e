#include "gg/body/skeleton.h"

namespace gg::body {

int Skeleton::find(std::string_view name) const {
  for (size_t j = 0; j < names.size(); ++j) {
    if (names[j] == name) return static_cast<int>(j);
  }
  return -1;
}

}  // namespace gg::body
