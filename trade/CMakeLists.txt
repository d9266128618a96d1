# The speed-accuracy study behind `rayfarm trade` (docs/trade.md): the Pareto front and its CSV.
add_library(rayfarm_trade INTERFACE)
target_include_directories(rayfarm_trade INTERFACE ${CMAKE_SOURCE_DIR})
target_link_libraries(rayfarm_trade INTERFACE rayfarm::render)
add_library(rayfarm::trade ALIAS rayfarm_trade)

rayfarm_add_test(trade_front_test SOURCES trade_front_test.cpp LIBS rayfarm::trade LABELS "trade")
