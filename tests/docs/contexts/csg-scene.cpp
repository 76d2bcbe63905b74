// docs/tutorials/05-csg-scene.md: statements with the example's CSG scene (examples/scenes/csg.hpp).
#include "csg.hpp"

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include <memory>

void docSnippet();
void docSnippet() {
@SNIPPET@
}
