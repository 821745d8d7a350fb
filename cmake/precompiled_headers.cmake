# Precompiled headers for the third-party headers that every translation unit of a target parses
# again: CLI11 (header-only in Debian: its whole implementation, about 5 s per file), nlohmann-json,
# Eigen, Boost.Math's distributions, GoogleTest and the standard library's heavier parts. Each
# target gets its own, compiled with its own flags (GCC uses a precompiled header only when the
# flags match), so the headers are parsed once per target instead of once per file.
# -DHRCSIM_PCH=OFF builds without them (every file then includes what it uses on its own: the
# sources never rely on a precompiled header for an include they lack).
option(HRCSIM_PCH "Precompile the heavy third-party headers once per target" ON)

function(hrcsim_precompile target)
  if(HRCSIM_PCH)
    target_precompile_headers(${target} PRIVATE ${ARGN})
  endif()
endfunction()
