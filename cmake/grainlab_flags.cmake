# Compiler flags shared by every grainlab target (applied through grainlab_apply_flags()).
#
# Floating point: a native build uses -march=native with FMA contraction (-ffp-contract=fast),
# which PERFORMANCE-NOTES measured as about x1.12 of the x1.4-1.6 native gain. Contraction changes
# results in the last bits, so the choice is one per build: bit-identity tests compare runs of the
# same binary, never across builds. A portable build (-DGRAINLAB_NATIVE=OFF) uses -O2 generic code
# with contraction off.
#
# -fno-math-errno: nothing reads errno after a math call (non-finite states are caught by the
# engine's own checks), and without it every sqrt carries a compare and a branch to the library
# call that would set errno. Results are unchanged (the same correctly rounded sqrt).
add_library(grainlab_flags INTERFACE)
target_compile_options(grainlab_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -fno-math-errno)
if(GRAINLAB_WARNINGS_AS_ERRORS)
  target_compile_options(grainlab_flags INTERFACE -Werror)
endif()
if(GRAINLAB_NATIVE)
  target_compile_options(grainlab_flags INTERFACE $<$<CONFIG:Release,RelWithDebInfo>:-O3> -march=native -ffp-contract=fast)
else()
  target_compile_options(grainlab_flags INTERFACE -ffp-contract=off)
endif()
if(GRAINLAB_SANITIZE)
  target_compile_options(grainlab_flags INTERFACE -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(grainlab_flags INTERFACE -fsanitize=address,undefined)
endif()
