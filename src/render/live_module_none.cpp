// A build without the live page's module (UNSTUCK_WASM off): `unstuck view --live` says how to
// build one.
#include "live_module.hpp"

namespace unstuck::render {

const char* live_module_js() {
  return nullptr;
}

}  // namespace unstuck::render
