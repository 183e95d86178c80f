# Warnings that every target of ours gets; third-party headers come in as SYSTEM includes.
add_library(scanstation_warnings INTERFACE)
target_compile_options(scanstation_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion
  # GCC 12 reports false -Wrestrict positives inside std::string concatenation (GCC bug 105329).
  -Wno-restrict)
