#pragma once
// Which instruction set the SIMD kernels (features, int8 networks) run on. Chosen once:
// the best the CPU supports among those compiled in, or the one EARSHOT_ISA names, so
// tests, benchmarks and replays can force each path.

#include <string>
#include <vector>

namespace earshot {

// x86: sse41 = SSSE3 + SSE4.1 (Pepper's Atom), avx2 = AVX2 + FMA, avx512 = AVX-512
// F/BW/VL/VNNI. aarch64: neon (Advanced SIMD), neon-dotprod (adds sdot, Armv8.2).
enum class Isa { scalar, sse41, avx2, avx512, neon, neon_dotprod };

const char* to_string(Isa isa);
// Throws std::invalid_argument listing the names.
Isa isa_from_string(const std::string& name);

// Kernels for it are part of this build (the Pepper toolchain fixes sse41 and leaves the
// AVX files out; aarch64 builds have neon and neon-dotprod).
bool isa_compiled(Isa isa);
// Compiled in and this CPU (and OS) can run it.
bool isa_runs_here(Isa isa);
// Every ISA that runs here, scalar first, best last.
std::vector<Isa> usable_isas();
Isa best_isa();

// The ISA components use unless told otherwise: $EARSHOT_ISA if set (throws
// std::invalid_argument when it names an unknown ISA or one this CPU cannot run),
// else best_isa().
Isa default_isa();
// The same check for a name given on a command line or in a configuration.
Isa usable_isa_from_string(const std::string& name);
// A setting's value: "auto" is default_isa(), anything else usable_isa_from_string().
Isa isa_of_setting(const std::string& value);

}  // namespace earshot
