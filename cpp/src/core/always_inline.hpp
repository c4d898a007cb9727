// Forced inlining for small kernels in hot loops (private to the library), where the compiler's
// own choice left them out of line: a call, argument spills and reloads per point or per cell.
#pragma once

#if defined(__GNUC__)
/// Before a function declaration: always inline it (implies `inline`).
#define LISSE_ALWAYS_INLINE __attribute__((always_inline)) inline
/// After a lambda's parameter list: always inline its calls.
#define LISSE_INLINE_LAMBDA __attribute__((always_inline))
#else
#define LISSE_ALWAYS_INLINE inline
#define LISSE_INLINE_LAMBDA
#endif
