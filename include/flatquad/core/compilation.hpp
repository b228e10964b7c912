// Header-only by default; optionally, the heaviest entry points compiled once.
//
// Every flatquad header is usable on its own: include it, link the CMake target of its
// dependencies, done. Code that calls the planner from many translation units (a test suite, a
// large autopilot) can instead compile the planner once, fmt-style:
//
//   FLATQUAD_SEPARATE_COMPILATION defined   plan() is only declared by its header
//                                           (planning/planner.hpp);
//   ... and FLATQUAD_COMPILING_LIBRARY      the one translation unit that defines it
//                                           (src/compiled/*.cpp, CMake target flatquad_compiled,
//                                           which sets FLATQUAD_SEPARATE_COMPILATION for all its
//                                           users so that every TU agrees).
//
// FLATQUAD_HEAVY_INLINE marks those entry points: `inline` header-only, nothing otherwise.
// FLATQUAD_DEFINE_HEAVY is 1 where their definitions are compiled.
#pragma once

#if defined(FLATQUAD_SEPARATE_COMPILATION)
#define FLATQUAD_HEAVY_INLINE
#if defined(FLATQUAD_COMPILING_LIBRARY)
#define FLATQUAD_DEFINE_HEAVY 1
#else
#define FLATQUAD_DEFINE_HEAVY 0
#endif
#else
#define FLATQUAD_HEAVY_INLINE inline
#define FLATQUAD_DEFINE_HEAVY 1
#endif
