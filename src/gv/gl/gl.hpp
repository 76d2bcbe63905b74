// The one place that pulls in the GL API (glad 2, GL 4.5 core + the extensions listed in
// third_party/glad/README.md). Include this instead of any system GL header.
#pragma once

#include <glad/gl.h>
