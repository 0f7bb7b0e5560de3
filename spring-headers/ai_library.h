/*
 * brAIIn's declaration of the Spring 106.0 Skirmish AI library ABI (AI interface "C", version 0.1):
 * the four functions a Skirmish AI library exports and the level-of-support answer.
 *
 * Layouts, names and numbers here must equal the engine's; tests/abi.rs checks them against the
 * engine's own headers. Everything else (order of files, comments, parameter names) is ours.
 */
#ifndef BRAIIN_AI_LIBRARY_H
#define BRAIIN_AI_LIBRARY_H

#include <stdbool.h>

struct SSkirmishAICallback;

/* How well a library claims to support an engine / interface version. */
enum LevelOfSupport {
	LOS_None,     /* would crash */
	LOS_Bad,      /* loads but does not play */
	LOS_Working,  /* plays, not using everything offered */
	LOS_Compleet, /* uses everything, tuned for a newer version */
	LOS_Optimal,  /* made for exactly this version */
	LOS_Unknown,  /* not asked (e.g. info read from a file) */
};

/* The library's exports as the engine's loader holds them. Every function but handleEvent is
 * optional. All int results: 0 = success. */
struct SSkirmishAILibrary {
	enum LevelOfSupport (*getLevelOfSupportFor)(const char* ai_name, const char* ai_version,
		const char* engine_version, int engine_number,
		const char* interface_name, const char* interface_version);
	/* Called once per AI instance; a non-zero result disables that instance. */
	int (*init)(int ai, const struct SSkirmishAICallback* callback);
	int (*release)(int ai);
	/* data points to the event struct of the topic (see ai_events.h). */
	int (*handleEvent)(int ai, int topic, const void* data);
};

/* The same four, as the exported symbols our library defines. */
enum LevelOfSupport getLevelOfSupportFor(const char* ai_name, const char* ai_version,
	const char* engine_version, int engine_number,
	const char* interface_name, const char* interface_version);
int init(int ai, const struct SSkirmishAICallback* callback);
int release(int ai);
int handleEvent(int ai, int topic, const void* data);

#endif
