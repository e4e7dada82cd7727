# Checks shared by the CLI test scripts (cmake -P): a failing wren command
# prints exactly one "wren: error:" line that contains the expected text.
function(wren_expect_one_error_line err text)
  string(REGEX MATCHALL "\n" newlines "${err}")
  list(LENGTH newlines err_lines)
  if(NOT err_lines EQUAL 1 OR NOT err MATCHES "^wren: error: ")
    message(FATAL_ERROR "expected one 'wren: error:' line, got: ${err}")
  endif()
  string(FIND "${err}" "${text}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "error '${err}' lacks '${text}'")
  endif()
endfunction()
