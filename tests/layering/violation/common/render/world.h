#pragma once
// Breaks the rule on purpose: the check must fail on this include.
#include "common/scene/scene.h"
