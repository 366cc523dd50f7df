// Facts about the host CPU that change which path is fastest on a software
// rasteriser (Mesa's llvmpipe runs the shaders on it).
#pragma once

namespace lamina {

// Whether CPUID names the vendor "GenuineIntel" (false off x86).
bool host_cpu_is_intel();

}  // namespace lamina
