// The host backend: a context another program made current (ParaView's
// render window). Its GetProcAddress is found at run time among the
// libraries the host loaded, for whichever API made the current context.
#include <dlfcn.h>

#include "lamina/common/error.h"
#include "lamina/gl/context.h"

namespace lamina {

namespace {

using CurrentContextFn = void* (*)();
using GetProcFn = void (*(*)(const char*))();

// The host's GetProcAddress, chosen once a current context is found.
GetProcFn host_get_proc = nullptr;

void (*host_proc_address(const char* name))() { return host_get_proc(name); }

template <typename T>
T host_symbol(const char* name) {
  return reinterpret_cast<T>(dlsym(RTLD_DEFAULT, name));
}

struct HostApi {
  const char* name;
  const char* current_context;
  const char* get_proc_address;
};

// GLX first: a display's context is what a desktop ParaView and pvbatch
// under X use; EGL and OSMesa are the headless builds'.
constexpr HostApi kHostApis[] = {
    {"GLX", "glXGetCurrentContext", "glXGetProcAddressARB"},
    {"EGL", "eglGetCurrentContext", "eglGetProcAddress"},
    {"OSMesa", "OSMesaGetCurrentContext", "OSMesaGetProcAddress"},
};

class HostContext final : public Context {
 public:
  HostContext(const char* api, GetProcFn get_proc) {
    platform_ = api;
    host_get_proc = get_proc;
    initialize_gl(&host_proc_address, false);
  }
  void make_current() override { bind_loader(); }
  Backend backend() const override { return Backend::host; }
};

}  // namespace

std::unique_ptr<Context> adopt_current_context() {
  for (const HostApi& api : kHostApis) {
    const auto current = host_symbol<CurrentContextFn>(api.current_context);
    const auto get_proc = host_symbol<GetProcFn>(api.get_proc_address);
    if (current && get_proc && current() != nullptr) return std::make_unique<HostContext>(api.name, get_proc);
  }
  throw_gl("host", "no GLX, EGL or OSMesa context is current on this thread");
}

}  // namespace lamina
