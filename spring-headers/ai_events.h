/*
 * brAIIn's declaration of the Spring 106.0 Skirmish AI events: the topic numbers handleEvent
 * receives and, per topic, the struct its data pointer points to. Unit fields hold unit ids;
 * a float* named ..._posF3 points to x, y, z.
 */
#ifndef BRAIIN_AI_EVENTS_H
#define BRAIIN_AI_EVENTS_H

#include <stdbool.h>

struct SSkirmishAICallback;

enum EventTopic {
	EVENT_NULL = 0,
	EVENT_INIT = 1,
	EVENT_RELEASE = 2,
	EVENT_UPDATE = 3,
	EVENT_MESSAGE = 4,
	EVENT_UNIT_CREATED = 5,
	EVENT_UNIT_FINISHED = 6,
	EVENT_UNIT_IDLE = 7,
	EVENT_UNIT_MOVE_FAILED = 8,
	EVENT_UNIT_DAMAGED = 9,
	EVENT_UNIT_DESTROYED = 10,
	EVENT_UNIT_GIVEN = 11,
	EVENT_UNIT_CAPTURED = 12,
	EVENT_ENEMY_ENTER_LOS = 13,
	EVENT_ENEMY_LEAVE_LOS = 14,
	EVENT_ENEMY_ENTER_RADAR = 15,
	EVENT_ENEMY_LEAVE_RADAR = 16,
	EVENT_ENEMY_DAMAGED = 17,
	EVENT_ENEMY_DESTROYED = 18,
	EVENT_WEAPON_FIRED = 19,
	EVENT_PLAYER_COMMAND = 20,
	EVENT_SEISMIC_PING = 21,
	EVENT_COMMAND_FINISHED = 22,
	EVENT_LOAD = 23,
	EVENT_SAVE = 24,
	EVENT_ENEMY_CREATED = 25,
	EVENT_ENEMY_FINISHED = 26,
	EVENT_LUA_MESSAGE = 27,
};

/* Lifecycle. */
struct SInitEvent { int skirmishAIId; const struct SSkirmishAICallback* callback; };
struct SReleaseEvent { int reason; };
struct SUpdateEvent { int frame; };
struct SLoadEvent { const char* file; };  /* read-only path */
struct SSaveEvent { const char* file; };  /* writable path */

/* Messages. */
struct SMessageEvent { int player; const char* message; };
struct SLuaMessageEvent { const char* inData; };

/* Our own units. attacker / builder: a unit id, or -1 if none or unseen. */
struct SUnitCreatedEvent { int unit; int builder; };
struct SUnitFinishedEvent { int unit; };
struct SUnitIdleEvent { int unit; };
struct SUnitMoveFailedEvent { int unit; };
struct SUnitDamagedEvent {
	int unit;
	int attacker;
	float damage;
	float* dir_posF3;
	int weaponDefId;
	bool paralyzer; /* paralysis, not real damage */
};
struct SUnitDestroyedEvent { int unit; int attacker; };
struct SUnitGivenEvent { int unitId; int oldTeamId; int newTeamId; };
struct SUnitCapturedEvent { int unitId; int oldTeamId; int newTeamId; };
struct SWeaponFiredEvent { int unitId; int weaponDefId; };
struct SCommandFinishedEvent { int unitId; int commandId; int commandTopicId; };
struct SPlayerCommandEvent {
	int* unitIds;
	int unitIds_size;
	int commandTopicId; /* a CommandTopic */
	int playerId;
};

/* Enemy units. */
struct SEnemyEnterLOSEvent { int enemy; };
struct SEnemyLeaveLOSEvent { int enemy; };
struct SEnemyEnterRadarEvent { int enemy; };
struct SEnemyLeaveRadarEvent { int enemy; };
struct SEnemyCreatedEvent { int enemy; };
struct SEnemyFinishedEvent { int enemy; };
struct SEnemyDamagedEvent {
	int enemy;
	int attacker;
	float damage;
	float* dir_posF3;
	int weaponDefId;
	bool paralyzer;
};
struct SEnemyDestroyedEvent { int enemy; int attacker; };
struct SSeismicPingEvent { float* pos_posF3; float strength; };

#endif
