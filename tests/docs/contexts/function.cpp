// Statements in a function body, with the library's public headers included.
#include <gv/gl/context.hpp>
#include <gv/gl/shader.hpp>
#include <gv/volume.hpp>

#include <memory>

void docSnippet();
void docSnippet() {
@SNIPPET@
}
