#pragma once
// What earshot::core's FFTW users share: FFTW's planner is not thread-safe, so every
// plan is made and destroyed under one lock (plans are made at construction, never per
// frame), plus aligned buffers and plans that free themselves.

#include <fftw3.h>

#include <cstddef>
#include <memory>
#include <mutex>
#include <new>
#include <type_traits>

namespace earshot::detail {

std::mutex& fftw_planner_mutex();

struct FftwFree {
  void operator()(void* p) const { fftwf_free(p); }
};
template <typename T>
using FftwBuffer = std::unique_ptr<T[], FftwFree>;

template <typename T>
FftwBuffer<T> fftw_alloc(std::size_t count) {
  void* p = fftwf_malloc(sizeof(T) * count);
  if (p == nullptr) throw std::bad_alloc();
  return FftwBuffer<T>(static_cast<T*>(p));
}

struct PlanDeleter {
  void operator()(fftwf_plan p) const {
    std::lock_guard<std::mutex> lock(fftw_planner_mutex());
    fftwf_destroy_plan(p);
  }
};
using Plan = std::unique_ptr<std::remove_pointer_t<fftwf_plan>, PlanDeleter>;

}  // namespace earshot::detail
