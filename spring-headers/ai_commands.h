/*
 * brAIIn's declaration of the Spring 106.0 Skirmish AI commands: what the callback's
 * Engine_handleCommand accepts. A command is a topic number plus a pointer to its struct; fields
 * named ret_... are filled in by the engine. A float* named ..._posF3 points to x, y, z; a short*
 * named ..._colorS3 to r, g, b.
 */
#ifndef BRAIIN_AI_COMMANDS_H
#define BRAIIN_AI_COMMANDS_H

#include <stdbool.h>

/* The toId that addresses the engine itself. */
#define COMMAND_TO_ID_ENGINE -1
/* facing of a build command that leaves the choice to the engine. */
#define UNIT_COMMAND_BUILD_NO_FACING -1

enum CommandTopic {
	COMMAND_NULL = 0,
	COMMAND_DRAWER_POINT_ADD = 1,
	COMMAND_DRAWER_LINE_ADD = 2,
	COMMAND_DRAWER_POINT_REMOVE = 3,
	COMMAND_SEND_START_POS = 4,
	COMMAND_CHEATS_SET_MY_INCOME_MULTIPLIER = 5,
	COMMAND_SEND_TEXT_MESSAGE = 6,
	COMMAND_SET_LAST_POS_MESSAGE = 7,
	COMMAND_SEND_RESOURCES = 8,
	COMMAND_SEND_UNITS = 9,
	COMMAND_UNUSED_0 = 10,
	COMMAND_UNUSED_1 = 11,
	COMMAND_GROUP_CREATE = 12,
	COMMAND_GROUP_ERASE = 13,
	COMMAND_GROUP_ADD_UNIT = 14,
	COMMAND_GROUP_REMOVE_UNIT = 15,
	COMMAND_PATH_INIT = 16,
	COMMAND_PATH_GET_APPROXIMATE_LENGTH = 17,
	COMMAND_PATH_GET_NEXT_WAYPOINT = 18,
	COMMAND_PATH_FREE = 19,
	COMMAND_CHEATS_GIVE_ME_RESOURCE = 20,
	COMMAND_CALL_LUA_RULES = 21,
	COMMAND_DRAWER_ADD_NOTIFICATION = 22,
	COMMAND_DRAWER_DRAW_UNIT = 23,
	COMMAND_DRAWER_PATH_START = 24,
	COMMAND_DRAWER_PATH_FINISH = 25,
	COMMAND_DRAWER_PATH_DRAW_LINE = 26,
	COMMAND_DRAWER_PATH_DRAW_LINE_AND_ICON = 27,
	COMMAND_DRAWER_PATH_DRAW_ICON_AT_LAST_POS = 28,
	COMMAND_DRAWER_PATH_BREAK = 29,
	COMMAND_DRAWER_PATH_RESTART = 30,
	COMMAND_DRAWER_FIGURE_CREATE_SPLINE = 31,
	COMMAND_DRAWER_FIGURE_CREATE_LINE = 32,
	COMMAND_DRAWER_FIGURE_SET_COLOR = 33,
	COMMAND_DRAWER_FIGURE_DELETE = 34,
	COMMAND_UNIT_BUILD = 35,
	COMMAND_UNIT_STOP = 36,
	COMMAND_UNIT_WAIT = 37,
	COMMAND_UNIT_WAIT_TIME = 38,
	COMMAND_UNIT_WAIT_DEATH = 39,
	COMMAND_UNIT_WAIT_SQUAD = 40,
	COMMAND_UNIT_WAIT_GATHER = 41,
	COMMAND_UNIT_MOVE = 42,
	COMMAND_UNIT_PATROL = 43,
	COMMAND_UNIT_FIGHT = 44,
	COMMAND_UNIT_ATTACK = 45,
	COMMAND_UNIT_ATTACK_AREA = 46,
	COMMAND_UNIT_GUARD = 47,
	COMMAND_UNIT_AI_SELECT = 48,
	COMMAND_UNIT_GROUP_ADD = 49,
	COMMAND_UNIT_GROUP_CLEAR = 50,
	COMMAND_UNIT_REPAIR = 51,
	COMMAND_UNIT_SET_FIRE_STATE = 52,
	COMMAND_UNIT_SET_MOVE_STATE = 53,
	COMMAND_UNIT_SET_BASE = 54,
	COMMAND_UNIT_SELF_DESTROY = 55,
	COMMAND_UNIT_SET_WANTED_MAX_SPEED = 56,
	COMMAND_UNIT_LOAD_UNITS = 57,
	COMMAND_UNIT_LOAD_UNITS_AREA = 58,
	COMMAND_UNIT_LOAD_ONTO = 59,
	COMMAND_UNIT_UNLOAD_UNITS_AREA = 60,
	COMMAND_UNIT_UNLOAD_UNIT = 61,
	COMMAND_UNIT_SET_ON_OFF = 62,
	COMMAND_UNIT_RECLAIM_UNIT = 63,
	COMMAND_UNIT_RECLAIM_AREA = 64,
	COMMAND_UNIT_CLOAK = 65,
	COMMAND_UNIT_STOCKPILE = 66,
	COMMAND_UNIT_D_GUN = 67,
	COMMAND_UNIT_D_GUN_POS = 68,
	COMMAND_UNIT_RESTORE_AREA = 69,
	COMMAND_UNIT_SET_REPEAT = 70,
	COMMAND_UNIT_SET_TRAJECTORY = 71,
	COMMAND_UNIT_RESURRECT = 72,
	COMMAND_UNIT_RESURRECT_AREA = 73,
	COMMAND_UNIT_CAPTURE = 74,
	COMMAND_UNIT_CAPTURE_AREA = 75,
	COMMAND_UNIT_SET_AUTO_REPAIR_LEVEL = 76,
	COMMAND_UNIT_SET_IDLE_MODE = 77,
	COMMAND_UNIT_CUSTOM = 78,
	COMMAND_CHEATS_GIVE_ME_NEW_UNIT = 79,
	COMMAND_TRACE_RAY = 80,
	COMMAND_PAUSE = 81,
	COMMAND_UNIT_RECLAIM_FEATURE = 82,
	COMMAND_DEBUG_DRAWER_GRAPH_SET_POS = 83,
	COMMAND_DEBUG_DRAWER_GRAPH_SET_SIZE = 84,
	COMMAND_DEBUG_DRAWER_GRAPH_LINE_ADD_POINT = 85,
	COMMAND_DEBUG_DRAWER_GRAPH_LINE_DELETE_POINTS = 86,
	COMMAND_DEBUG_DRAWER_GRAPH_LINE_SET_COLOR = 87,
	COMMAND_DEBUG_DRAWER_GRAPH_LINE_SET_LABEL = 88,
	COMMAND_DEBUG_DRAWER_OVERLAYTEXTURE_ADD = 89,
	COMMAND_DEBUG_DRAWER_OVERLAYTEXTURE_UPDATE = 90,
	COMMAND_DEBUG_DRAWER_OVERLAYTEXTURE_DELETE = 91,
	COMMAND_DEBUG_DRAWER_OVERLAYTEXTURE_SET_POS = 92,
	COMMAND_DEBUG_DRAWER_OVERLAYTEXTURE_SET_SIZE = 93,
	COMMAND_DEBUG_DRAWER_OVERLAYTEXTURE_SET_LABEL = 94,
	COMMAND_TRACE_RAY_FEATURE = 95,
	COMMAND_CALL_LUA_UI = 96,
};

/* Bits of a unit command's options: as if given with these keys held. */
enum UnitCommandOptions {
	UNIT_COMMAND_OPTION_INTERNAL_ORDER = 1 << 3,
	UNIT_COMMAND_OPTION_RIGHT_MOUSE_KEY = 1 << 4,
	UNIT_COMMAND_OPTION_SHIFT_KEY = 1 << 5, /* append to the queue instead of replacing it */
	UNIT_COMMAND_OPTION_CONTROL_KEY = 1 << 6,
	UNIT_COMMAND_OPTION_ALT_KEY = 1 << 7,
};

/* ---- game, economy, cheats ---- */
struct SSendStartPosCommand { bool ready; float* pos_posF3; };
struct SSendTextMessageCommand { const char* text; int zone; };
struct SSetLastPosMessageCommand { float* pos_posF3; };
struct SPauseCommand { bool enable; const char* reason; };
struct SSendResourcesCommand { int resourceId; float amount; int receivingTeamId; bool ret_isExecuted; };
struct SSendUnitsCommand { int* unitIds; int unitIds_size; int receivingTeamId; int ret_sentUnits; };
struct SSetMyIncomeMultiplierCheatCommand { float factor; };
struct SGiveMeResourceCheatCommand { int resourceId; float amount; };
struct SGiveMeNewUnitCheatCommand { int unitDefId; float* pos_posF3; int ret_newUnitId; };
struct SCallLuaRulesCommand { const char* inData; int inSize; char* ret_outData; };
struct SCallLuaUICommand { const char* inData; int inSize; char* ret_outData; };

/* ---- groups and paths ---- */
struct SCreateGroupCommand { int ret_groupId; };
struct SEraseGroupCommand { int groupId; };
struct SInitPathCommand {
	float* start_posF3; float* end_posF3; int pathType; float goalRadius; int ret_pathId;
};
struct SGetApproximateLengthPathCommand {
	float* start_posF3; float* end_posF3; int pathType; float goalRadius;
	float ret_approximatePathLength;
};
struct SGetNextWaypointPathCommand { int pathId; float* ret_nextWaypoint_posF3_out; };
struct SFreePathCommand { int pathId; };

/* ---- ray traces ---- */
struct STraceRayCommand {
	float* rayPos_posF3; float* rayDir_posF3; float rayLen; int srcUnitId; int ret_hitUnitId; int flags;
};
struct SFeatureTraceRayCommand {
	float* rayPos_posF3; float* rayDir_posF3; float rayLen; int srcUnitId; int ret_hitFeatureId;
	int flags;
};

/* ---- map drawing ---- */
struct SAddNotificationDrawerCommand { float* pos_posF3; short* color_colorS3; short alpha; };
struct SAddPointDrawCommand { float* pos_posF3; const char* label; };
struct SRemovePointDrawCommand { float* pos_posF3; };
struct SAddLineDrawCommand { float* posFrom_posF3; float* posTo_posF3; };
struct SStartPathDrawerCommand { float* pos_posF3; short* color_colorS3; short alpha; };
struct SFinishPathDrawerCommand { bool iAmUseless; }; /* C forbids empty structs */
struct SDrawLinePathDrawerCommand { float* endPos_posF3; short* color_colorS3; short alpha; };
struct SDrawLineAndIconPathDrawerCommand {
	int cmdId; float* endPos_posF3; short* color_colorS3; short alpha;
};
struct SDrawIconAtLastPosPathDrawerCommand { int cmdId; };
struct SBreakPathDrawerCommand { float* endPos_posF3; short* color_colorS3; short alpha; };
struct SRestartPathDrawerCommand { bool sameColor; };
struct SCreateSplineFigureDrawerCommand {
	float* pos1_posF3; float* pos2_posF3; float* pos3_posF3; float* pos4_posF3;
	float width; bool arrow; int lifeTime; int figureGroupId; int ret_newFigureGroupId;
};
struct SCreateLineFigureDrawerCommand {
	float* pos1_posF3; float* pos2_posF3;
	float width; bool arrow; int lifeTime; int figureGroupId; int ret_newFigureGroupId;
};
struct SSetColorFigureDrawerCommand { int figureGroupId; short* color_colorS3; short alpha; };
struct SDeleteFigureDrawerCommand { int figureGroupId; };
struct SDrawUnitDrawerCommand {
	int toDrawUnitDefId; float* pos_posF3; float rotation; int lifeTime; int teamId;
	bool transparent; bool drawBorder; int facing;
};

/* ---- debug drawing: graphs and overlay textures ---- */
struct SSetPositionGraphDrawerDebugCommand { float x; float y; };
struct SSetSizeGraphDrawerDebugCommand { float w; float h; };
struct SAddPointLineGraphDrawerDebugCommand { int lineId; float x; float y; };
struct SDeletePointsLineGraphDrawerDebugCommand { int lineId; int numPoints; };
struct SSetColorLineGraphDrawerDebugCommand { int lineId; short* color_colorS3; };
struct SSetLabelLineGraphDrawerDebugCommand { int lineId; const char* label; };
struct SAddOverlayTextureDrawerDebugCommand { int ret_overlayTextureId; const float* texData; int w; int h; };
struct SUpdateOverlayTextureDrawerDebugCommand {
	int overlayTextureId; const float* texData; int x; int y; int w; int h;
};
struct SDeleteOverlayTextureDrawerDebugCommand { int overlayTextureId; };
struct SSetPositionOverlayTextureDrawerDebugCommand { int overlayTextureId; float x; float y; };
struct SSetSizeOverlayTextureDrawerDebugCommand { int overlayTextureId; float w; float h; };
struct SSetLabelOverlayTextureDrawerDebugCommand { int overlayTextureId; const char* label; };

/* ---- unit orders ----
 * Every unit order starts with the same four fields: the unit, its group (-1: none), the option
 * bits (UnitCommandOptions) and a time-out in frames (INT_MAX: none). */
#define BRAIIN_UNIT_ORDER int unitId; int groupId; short options; int timeOut

struct SBuildUnitCommand { BRAIIN_UNIT_ORDER; int toBuildUnitDefId; float* buildPos_posF3; int facing; };
struct SStopUnitCommand { BRAIIN_UNIT_ORDER; };
struct SWaitUnitCommand { BRAIIN_UNIT_ORDER; };
struct STimeWaitUnitCommand { BRAIIN_UNIT_ORDER; int time; };
struct SDeathWaitUnitCommand { BRAIIN_UNIT_ORDER; int toDieUnitId; };
struct SSquadWaitUnitCommand { BRAIIN_UNIT_ORDER; int numUnits; };
struct SGatherWaitUnitCommand { BRAIIN_UNIT_ORDER; };
struct SMoveUnitCommand { BRAIIN_UNIT_ORDER; float* toPos_posF3; };
struct SPatrolUnitCommand { BRAIIN_UNIT_ORDER; float* toPos_posF3; };
struct SFightUnitCommand { BRAIIN_UNIT_ORDER; float* toPos_posF3; };
struct SAttackUnitCommand { BRAIIN_UNIT_ORDER; int toAttackUnitId; };
struct SAttackAreaUnitCommand { BRAIIN_UNIT_ORDER; float* toAttackPos_posF3; float radius; };
struct SGuardUnitCommand { BRAIIN_UNIT_ORDER; int toGuardUnitId; };
struct SAiSelectUnitCommand { BRAIIN_UNIT_ORDER; };
struct SGroupAddUnitCommand { BRAIIN_UNIT_ORDER; int toGroupId; };
struct SGroupClearUnitCommand { BRAIIN_UNIT_ORDER; };
struct SRepairUnitCommand { BRAIIN_UNIT_ORDER; int toRepairUnitId; };
struct SSetFireStateUnitCommand { BRAIIN_UNIT_ORDER; int fireState; };
struct SSetMoveStateUnitCommand { BRAIIN_UNIT_ORDER; int moveState; };
struct SSetBaseUnitCommand { BRAIIN_UNIT_ORDER; float* basePos_posF3; };
struct SSelfDestroyUnitCommand { BRAIIN_UNIT_ORDER; };
struct SLoadUnitsUnitCommand { BRAIIN_UNIT_ORDER; int* toLoadUnitIds; int toLoadUnitIds_size; };
struct SLoadUnitsAreaUnitCommand { BRAIIN_UNIT_ORDER; float* pos_posF3; float radius; };
struct SLoadOntoUnitCommand { BRAIIN_UNIT_ORDER; int transporterUnitId; };
struct SUnloadUnitCommand { BRAIIN_UNIT_ORDER; float* toPos_posF3; int toUnloadUnitId; };
struct SUnloadUnitsAreaUnitCommand { BRAIIN_UNIT_ORDER; float* toPos_posF3; float radius; };
struct SSetOnOffUnitCommand { BRAIIN_UNIT_ORDER; bool on; };
struct SReclaimUnitUnitCommand { BRAIIN_UNIT_ORDER; int toReclaimUnitId; };
struct SReclaimFeatureUnitCommand { BRAIIN_UNIT_ORDER; int toReclaimFeatureId; };
struct SReclaimAreaUnitCommand { BRAIIN_UNIT_ORDER; float* pos_posF3; float radius; };
struct SCloakUnitCommand { BRAIIN_UNIT_ORDER; bool cloak; };
struct SStockpileUnitCommand { BRAIIN_UNIT_ORDER; };
struct SDGunUnitCommand { BRAIIN_UNIT_ORDER; int toAttackUnitId; };
struct SDGunPosUnitCommand { BRAIIN_UNIT_ORDER; float* pos_posF3; };
struct SRestoreAreaUnitCommand { BRAIIN_UNIT_ORDER; float* pos_posF3; float radius; };
struct SSetRepeatUnitCommand { BRAIIN_UNIT_ORDER; bool repeat; };
struct SSetTrajectoryUnitCommand { BRAIIN_UNIT_ORDER; int trajectory; };
struct SResurrectUnitCommand { BRAIIN_UNIT_ORDER; int toResurrectFeatureId; };
struct SResurrectAreaUnitCommand { BRAIIN_UNIT_ORDER; float* pos_posF3; float radius; };
struct SCaptureUnitCommand { BRAIIN_UNIT_ORDER; int toCaptureUnitId; };
struct SCaptureAreaUnitCommand { BRAIIN_UNIT_ORDER; float* pos_posF3; float radius; };
struct SSetAutoRepairLevelUnitCommand { BRAIIN_UNIT_ORDER; int autoRepairLevel; };
struct SSetIdleModeUnitCommand { BRAIIN_UNIT_ORDER; int idleMode; };
struct SCustomUnitCommand { BRAIIN_UNIT_ORDER; int cmdId; float* params; int params_size; };

#endif
