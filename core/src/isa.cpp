#include "earshot/core/isa.hpp"

#include <cstdlib>
#include <stdexcept>

#include "kernels/kernel_set.hpp"

#if defined(__aarch64__)
#include <asm/hwcap.h>
#include <sys/auxv.h>
#endif

namespace earshot {

namespace {

constexpr Isa kAll[] = {Isa::scalar, Isa::sse41, Isa::avx2,
                        Isa::avx512, Isa::neon,  Isa::neon_dotprod};

bool cpu_has(Isa isa) {
  switch (isa) {
    case Isa::scalar: return true;
#if defined(__i386__) || defined(__x86_64__)
    // libgcc's checks include the OS saving the wider registers (XGETBV).
    case Isa::sse41: return __builtin_cpu_supports("ssse3") && __builtin_cpu_supports("sse4.1");
    case Isa::avx2: return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case Isa::avx512:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
             __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512vnni");
#endif
#if defined(__aarch64__)
    case Isa::neon: return true;  // part of the aarch64 baseline
    case Isa::neon_dotprod: return (getauxval(AT_HWCAP) & HWCAP_ASIMDDP) != 0;
#endif
    default: return false;
  }
}

}  // namespace

const char* to_string(Isa isa) {
  switch (isa) {
    case Isa::scalar: return "scalar";
    case Isa::sse41: return "sse41";
    case Isa::avx2: return "avx2";
    case Isa::avx512: return "avx512";
    case Isa::neon: return "neon";
    case Isa::neon_dotprod: return "neon-dotprod";
  }
  return "?";
}

Isa isa_from_string(const std::string& name) {
  for (Isa isa : kAll) {
    if (name == to_string(isa)) return isa;
  }
  throw std::invalid_argument("unknown instruction set '" + name +
                              "': expected scalar, sse41, avx2, avx512, neon or neon-dotprod");
}

bool isa_compiled(Isa isa) { return kernel_set(isa) != nullptr; }

bool isa_runs_here(Isa isa) { return isa_compiled(isa) && cpu_has(isa); }

std::vector<Isa> usable_isas() {
  std::vector<Isa> isas;
  for (Isa isa : kAll) {
    if (isa_runs_here(isa)) isas.push_back(isa);
  }
  return isas;
}

Isa best_isa() {
  static const Isa best = usable_isas().back();
  return best;
}

Isa usable_isa_from_string(const std::string& name) {
  const Isa isa = isa_from_string(name);
  if (!isa_runs_here(isa)) {
    std::string usable;
    for (Isa u : usable_isas()) usable += std::string(usable.empty() ? "" : ", ") + to_string(u);
    throw std::invalid_argument(
        std::string("instruction set '") + name + "' " +
        (isa_compiled(isa) ? "is not supported by this CPU" : "is not compiled into this build") +
        " (usable here: " + usable + ")");
  }
  return isa;
}

Isa default_isa() {
  const char* forced = std::getenv("EARSHOT_ISA");
  if (forced == nullptr || *forced == '\0') return best_isa();
  try {
    return usable_isa_from_string(forced);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("EARSHOT_ISA: ") + e.what());
  }
}

Isa isa_of_setting(const std::string& value) {
  return value == "auto" ? default_isa() : usable_isa_from_string(value);
}

}  // namespace earshot
