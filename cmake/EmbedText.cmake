# Writes OUTPUT as C++ raw string literals holding INPUT's text (for #include in a .cpp).
include(${CMAKE_CURRENT_LIST_DIR}/EmbedCommon.cmake)
file(READ ${INPUT} text)
gv_raw_string_literals("${text}" pieces)
gv_write_if_changed(${OUTPUT} "${pieces}")
