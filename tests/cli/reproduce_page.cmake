# Runs a small `aquapath-sim reproduce` (a few experiments, one of them in network mode, 20 layouts
# for the claims) and opens its page in headless Chromium: every experiment and every figure must
# be in the rendered DOM.
# -D SIM=path -D SRC=source dir -D OUT=scratch dir. Prints "SKIP: …" (ctest skips) without chromium.
file(REMOVE_RECURSE ${OUT})
set(ids table-5-1 table-5-7 fig-5-5 fig-5-33 claim-5-10 ext-schedules-default)
execute_process(COMMAND ${SIM} reproduce --experiments ${SRC}/deploy/experiments --out ${OUT} --jobs 2 --layouts 20
                        --only ${ids}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT EXISTS ${OUT}/index.html OR NOT EXISTS ${OUT}/report.md OR NOT EXISTS ${OUT}/reproduce.json)
  message(FATAL_ERROR "reproduce: rc=${rc} out=${out} err=${err}")
endif()
file(READ ${OUT}/reproduce.json json)
string(JSON experiments LENGTH "${json}" experiments)
string(JSON figures GET "${json}" figures)
list(LENGTH ids expected)
if(NOT experiments EQUAL expected OR figures LESS 10)
  message(FATAL_ERROR "reproduce.json: ${experiments} experiments (expected ${expected}), ${figures} figures")
endif()
# Table 5.1's first two layouts and Table 5.7's initial posteriors reproduce, and the page says so.
string(JSON verdict GET "${json}" experiments 0 rows 0 verdict)
string(JSON initial GET "${json}" experiments 1 rows 0 cells 2 verdict)
if(NOT verdict STREQUAL "reproduced" OR NOT initial STREQUAL "reproduced")
  message(FATAL_ERROR "reproduce.json: Table 5.1 row 1 '${verdict}', Table 5.7 initial posterior '${initial}'")
endif()
# The extension runs in network mode: its rows carry bytes on air, and the page marks it as not
# a thesis claim.
string(JSON mode GET "${json}" experiments 5 mode)
string(JSON bytes GET "${json}" experiments 5 rows 3 cells 1 ours)
if(NOT mode STREQUAL "network" OR NOT bytes GREATER 0)
  message(FATAL_ERROR "reproduce.json: ext-schedules-default mode '${mode}', bytes '${bytes}'")
endif()

find_program(CHROMIUM NAMES chromium chromium-browser google-chrome)
if(NOT CHROMIUM)
  message("SKIP: chromium is not installed (deploy/setup.sh installs it): the page was written but not rendered")
  return()
endif()
execute_process(COMMAND ${CHROMIUM} --headless --no-sandbox --disable-gpu --no-first-run --user-data-dir=${OUT}/chromium
                        --dump-dom file://${OUT}/index.html
                RESULT_VARIABLE rc OUTPUT_VARIABLE dom ERROR_VARIABLE err TIMEOUT 120)
if(NOT rc EQUAL 0 OR NOT dom MATCHES "</html>")
  message(FATAL_ERROR "chromium --dump-dom: rc=${rc} err=${err}")
endif()
function(count pattern var)
  string(REGEX MATCHALL "${pattern}" found "${dom}")
  list(LENGTH found n)
  set(${var} ${n} PARENT_SCOPE)
endfunction()
count("<section class=\"experiment\"" sections)
count("<figure class=\"fig\"" figure_elements)
count("<svg[ >]" svgs)
count("</svg>" svg_ends)
count("<polyline|<rect|<circle" shapes)
if(NOT sections EQUAL experiments OR NOT figure_elements EQUAL figures OR NOT svgs EQUAL figures
   OR NOT svg_ends EQUAL figures OR shapes LESS figures)
  message(FATAL_ERROR "rendered page: ${sections} experiments of ${experiments}, ${figure_elements} figures and "
                      "${svgs} / ${svg_ends} svg elements of ${figures}, ${shapes} shapes")
endif()
foreach(id ${ids})
  if(NOT dom MATCHES "id=\"${id}\"")
    message(FATAL_ERROR "rendered page: no section for ${id}")
  endif()
endforeach()
if(NOT dom MATCHES "this project(&apos;|')s extension, not a thesis claim")
  message(FATAL_ERROR "rendered page: the extension is not marked as such")
endif()
message(STATUS "rendered page: ${sections} experiments, ${figure_elements} figures, ${shapes} shapes")
