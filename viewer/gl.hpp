#pragma once
// OpenGL 3.3 core entry points. Mesa's libGL (and every Linux GL driver) exports them directly, so no
// loader library is needed.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>
