# The speed-accuracy study behind `rayfarm trade` (docs/trade.md): the sweep plan, the reference
# cache, the measurements, the Pareto front and the reports. The command line only fills its
# options (cli/trade_command.cpp).
rayfarm_add_library(trade DEPS rayfarm::render rayfarm::scene rayfarm::image rayfarm::net
                    rayfarm::util TEST_LABELS "trade")
