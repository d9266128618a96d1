#pragma once
#include "common/render/world.h"
