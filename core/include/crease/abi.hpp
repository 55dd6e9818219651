#pragma once
// The plugin ABI tag: crease version + compiler + the flags that change object layout. A plugin
// built with a different tag is refused at load time (Boost.DLL pitfall: every library must be
// built with the same compiler, standard library ABI and Eigen alignment settings).
#include <Eigen/Core>
#include <crease/version.hpp>

#define CREASE_ABI_STR2(x) #x
#define CREASE_ABI_STR(x) CREASE_ABI_STR2(x)

#if defined(__clang__)
#define CREASE_ABI_COMPILER "clang-" CREASE_ABI_STR(__clang_major__)
#elif defined(__GNUC__)
#define CREASE_ABI_COMPILER "gcc-" CREASE_ABI_STR(__GNUC__)
#else
#define CREASE_ABI_COMPILER "unknown-compiler"
#endif

#ifndef _GLIBCXX_USE_CXX11_ABI
#define _GLIBCXX_USE_CXX11_ABI 1
#endif

#ifdef CREASE_ABI_TAG_OVERRIDE  // only for the broken-plugin test fixture
#define CREASE_ABI_TAG CREASE_ABI_TAG_OVERRIDE
#else
#define CREASE_ABI_TAG                                                                          \
  "crease-" CREASE_VERSION_STRING "|" CREASE_ABI_COMPILER "|cxx" CREASE_ABI_STR(__cplusplus)   \
  "|entry3|glibcxx11abi" CREASE_ABI_STR(_GLIBCXX_USE_CXX11_ABI) "|eigen-align" CREASE_ABI_STR(\
      EIGEN_MAX_STATIC_ALIGN_BYTES)
#endif

namespace crease {
/// The tag of the library that includes this header, fixed at compile time.
inline const char* abi_tag() { return CREASE_ABI_TAG; }
/// The tag the core library was compiled with (out of line, in core).
const char* core_abi_tag();
}  // namespace crease
