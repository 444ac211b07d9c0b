find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

# The reference renderer: its parts, scenes, analytic coverage and invariants, the command,
# and image diffs of small renders against renderer/tests/ref/. Beside the renderer, as the
# viewer's tests are beside the viewer; they use tests/'s helpers (cryptomatte_unit_test,
# tests/support).
foreach(t IN ITEMS test_renderer_sampling test_renderer_scene test_renderer_analytic test_renderer_scanline)
  cryptomatte_unit_test(${t})
  target_link_libraries(${t} PRIVATE cryptomatte_renderer cryptomatte_test_support)
endforeach()
cryptomatte_unit_test(test_renderer_cli)
cryptomatte_unit_test(test_renderer_image_diff)
foreach(t IN ITEMS test_renderer_cli test_renderer_image_diff)
  target_link_libraries(${t} PRIVATE cryptomatte_renderer cryptomatte_test_support)
  target_compile_definitions(${t} PRIVATE CRYPTOMATTE_RENDER="$<TARGET_FILE:cryptomatte_render>")
  add_dependencies(${t} cryptomatte_render)
endforeach()
