/* Compiled as strict C99 with -pedantic-errors -Werror (tests/capi.cmake): t3dv/t3dv.h is a C
 * header with no C++ or compiler extensions in its declarations. */
#include "t3dv/t3dv.h"

int t3dv_c99_header_check(void);
int t3dv_c99_header_check(void) {
  t3dv_settings s;
  t3dv_default_settings(&s);
  return (int)(s.struct_size == sizeof s) + (int)(t3dv_version() == T3DV_VERSION);
}
