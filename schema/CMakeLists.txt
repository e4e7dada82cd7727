# The plan's flatbuffers schema; the generated header is the only product.
add_library(wren_schema INTERFACE)
