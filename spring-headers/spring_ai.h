/* brAIIn's declaration of the Spring 106.0 Skirmish AI ABI (AI interface C 0.1), all of it. */
#ifndef BRAIIN_SPRING_AI_H
#define BRAIIN_SPRING_AI_H

#include "ai_library.h"
#include "ai_callback.h"
#include "ai_events.h"
#include "ai_commands.h"

#endif
