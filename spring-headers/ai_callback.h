/*
 * brAIIn's declaration of the Spring 106.0 Skirmish AI callback table: the functions the engine
 * hands to init(). Field order, names and function types must equal the engine's exactly (the
 * struct is read by offset); tests/abi.rs checks that against the engine's own header.
 *
 * Every function takes the calling AI's id first. Parameter names (ours) follow one scheme:
 *   def      unit def id (valid ids start at 1; an invalid one may crash the engine)
 *   unit     unit id               res      resource id (Metal, Energy: see getResourceByName)
 *   wdef     weapon def id         fdef     feature def id
 *   feature  feature id            team     team id
 *   group    group id              mount    weapon mount index of a unit def / unit weapon index
 *   cmd      command index in a unit's queue or supported-command list
 *   pos      float[3] in (x, y, z) out      float[3] filled by the engine
 *   color    short[3] filled by the engine (r, g, b)
 *   ids, max an array the engine fills with at most max entries; the result is the number of
 *            entries available (call with ids = NULL, max = 0 to ask for the count)
 *   keys, values  parallel arrays of strings the engine fills; the result is their length
 */
#ifndef BRAIIN_AI_CALLBACK_H
#define BRAIIN_AI_CALLBACK_H

#include <stdbool.h>

#define BRAIIN_CB(ret, name, ...) ret (*name)(int ai, ##__VA_ARGS__)

struct SSkirmishAICallback {
	/* ---- commands: topic + struct from ai_commands.h; < 0 means refused ---- */
	BRAIIN_CB(int, Engine_handleCommand, int to, int command_id, int topic, void* data);
	BRAIIN_CB(int, Engine_executeCommand, int unit, int group, void* data);

	/* ---- engine version ---- */
	BRAIIN_CB(const char*, Engine_Version_getMajor);
	BRAIIN_CB(const char*, Engine_Version_getMinor);
	BRAIIN_CB(const char*, Engine_Version_getPatchset);
	BRAIIN_CB(const char*, Engine_Version_getCommits);
	BRAIIN_CB(const char*, Engine_Version_getHash);
	BRAIIN_CB(const char*, Engine_Version_getBranch);
	BRAIIN_CB(const char*, Engine_Version_getAdditional);
	BRAIIN_CB(const char*, Engine_Version_getBuildTime);
	BRAIIN_CB(bool, Engine_Version_isRelease);
	BRAIIN_CB(const char*, Engine_Version_getNormal);
	BRAIIN_CB(const char*, Engine_Version_getSync);
	BRAIIN_CB(const char*, Engine_Version_getFull);

	/* ---- teams, AI instances, AIInfo.lua values and lobby options (AIOptions.lua) ---- */
	BRAIIN_CB(int, Teams_getSize);
	BRAIIN_CB(int, SkirmishAIs_getSize);
	BRAIIN_CB(int, SkirmishAIs_getMax);
	BRAIIN_CB(int, SkirmishAI_getTeamId);
	BRAIIN_CB(int, SkirmishAI_Info_getSize);
	BRAIIN_CB(const char*, SkirmishAI_Info_getKey, int index);
	BRAIIN_CB(const char*, SkirmishAI_Info_getValue, int index);
	BRAIIN_CB(const char*, SkirmishAI_Info_getDescription, int index);
	BRAIIN_CB(const char*, SkirmishAI_Info_getValueByKey, const char* key);
	BRAIIN_CB(int, SkirmishAI_OptionValues_getSize);
	BRAIIN_CB(const char*, SkirmishAI_OptionValues_getKey, int index);
	BRAIIN_CB(const char*, SkirmishAI_OptionValues_getValue, int index);
	BRAIIN_CB(const char*, SkirmishAI_OptionValues_getValueByKey, const char* key);

	/* ---- logging: lines reach infolog.txt ---- */
	BRAIIN_CB(void, Log_log, const char* text);
	BRAIIN_CB(void, Log_exception, const char* text, int severity, bool die);

	/* ---- data dirs: path is a buffer of path_max bytes the engine fills; allocatePath returns
	 * a malloc'ed string the caller frees ---- */
	BRAIIN_CB(char, DataDirs_getPathSeparator);
	BRAIIN_CB(const char*, DataDirs_getConfigDir);
	BRAIIN_CB(const char*, DataDirs_getWriteableDir);
	BRAIIN_CB(bool, DataDirs_locatePath, char* path, int path_max, const char* rel, bool writable, bool create, bool dir, bool common);
	BRAIIN_CB(char*, DataDirs_allocatePath, const char* rel, bool writable, bool create, bool dir, bool common);
	BRAIIN_CB(int, DataDirs_Roots_getSize);
	BRAIIN_CB(bool, DataDirs_Roots_getDir, char* path, int path_max, int index);
	BRAIIN_CB(bool, DataDirs_Roots_locatePath, char* path, int path_max, const char* rel, bool writable, bool create, bool dir);
	BRAIIN_CB(char*, DataDirs_Roots_allocatePath, const char* rel, bool writable, bool create, bool dir);

	/* ---- the game ---- */
	BRAIIN_CB(int, Game_getCurrentFrame);
	BRAIIN_CB(int, Game_getAiInterfaceVersion);
	BRAIIN_CB(int, Game_getMyTeam);
	BRAIIN_CB(int, Game_getMyAllyTeam);
	BRAIIN_CB(int, Game_getPlayerTeam, int player);
	BRAIIN_CB(int, Game_getTeams);
	BRAIIN_CB(const char*, Game_getTeamSide, int team);
	BRAIIN_CB(void, Game_getTeamColor, int team, short* color);
	BRAIIN_CB(float, Game_getTeamIncomeMultiplier, int team);
	BRAIIN_CB(int, Game_getTeamAllyTeam, int team);
	BRAIIN_CB(float, Game_getTeamResourceCurrent, int team, int res);
	BRAIIN_CB(float, Game_getTeamResourceIncome, int team, int res);
	BRAIIN_CB(float, Game_getTeamResourceUsage, int team, int res);
	BRAIIN_CB(float, Game_getTeamResourceStorage, int team, int res);
	BRAIIN_CB(float, Game_getTeamResourcePull, int team, int res);
	BRAIIN_CB(float, Game_getTeamResourceShare, int team, int res);
	BRAIIN_CB(float, Game_getTeamResourceSent, int team, int res);
	BRAIIN_CB(float, Game_getTeamResourceReceived, int team, int res);
	BRAIIN_CB(float, Game_getTeamResourceExcess, int team, int res);
	BRAIIN_CB(bool, Game_isAllied, int ally_team_a, int ally_team_b);
	BRAIIN_CB(bool, Game_isDebugModeEnabled);
	BRAIIN_CB(int, Game_getMode);
	BRAIIN_CB(bool, Game_isPaused);
	BRAIIN_CB(float, Game_getSpeedFactor);
	BRAIIN_CB(const char*, Game_getSetupScript);
	BRAIIN_CB(int, Game_getCategoryFlag, const char* category);
	BRAIIN_CB(int, Game_getCategoriesFlag, const char* categories);
	BRAIIN_CB(void, Game_getCategoryName, int flag, char* name, int name_max);
	BRAIIN_CB(float, Game_getRulesParamFloat, const char* param, float fallback);
	BRAIIN_CB(const char*, Game_getRulesParamString, const char* param, const char* fallback);

	/* ---- the local player's view ---- */
	BRAIIN_CB(float, Gui_getViewRange);
	BRAIIN_CB(float, Gui_getScreenX);
	BRAIIN_CB(float, Gui_getScreenY);
	BRAIIN_CB(void, Gui_Camera_getDirection, float* out);
	BRAIIN_CB(void, Gui_Camera_getPosition, float* out);

	/* ---- cheats ---- */
	BRAIIN_CB(bool, Cheats_isEnabled);
	BRAIIN_CB(bool, Cheats_setEnabled, bool on);
	BRAIIN_CB(bool, Cheats_setEventsEnabled, bool on);
	BRAIIN_CB(bool, Cheats_isOnlyPassive);

	/* ---- resources and our team's economy ---- */
	BRAIIN_CB(int, getResources);
	BRAIIN_CB(int, getResourceByName, const char* name);
	BRAIIN_CB(const char*, Resource_getName, int res);
	BRAIIN_CB(float, Resource_getOptimum, int res);
	BRAIIN_CB(float, Economy_getCurrent, int res);
	BRAIIN_CB(float, Economy_getIncome, int res);
	BRAIIN_CB(float, Economy_getUsage, int res);
	BRAIIN_CB(float, Economy_getStorage, int res);
	BRAIIN_CB(float, Economy_getPull, int res);
	BRAIIN_CB(float, Economy_getShare, int res);
	BRAIIN_CB(float, Economy_getSent, int res);
	BRAIIN_CB(float, Economy_getReceived, int res);
	BRAIIN_CB(float, Economy_getExcess, int res);

	/* ---- files of the game's virtual file system ---- */
	BRAIIN_CB(int, File_getSize, const char* file);
	BRAIIN_CB(bool, File_getContent, const char* file, void* buffer, int buffer_len);

	/* ---- unit defs ---- */
	BRAIIN_CB(int, getUnitDefs, int* ids, int max);
	BRAIIN_CB(int, getUnitDefByName, const char* name);
	BRAIIN_CB(float, UnitDef_getHeight, int def);
	BRAIIN_CB(float, UnitDef_getRadius, int def);
	BRAIIN_CB(const char*, UnitDef_getName, int def);
	BRAIIN_CB(const char*, UnitDef_getHumanName, int def);
	BRAIIN_CB(float, UnitDef_getUpkeep, int def, int res);
	BRAIIN_CB(float, UnitDef_getResourceMake, int def, int res);
	BRAIIN_CB(float, UnitDef_getMakesResource, int def, int res);
	BRAIIN_CB(float, UnitDef_getCost, int def, int res);
	BRAIIN_CB(float, UnitDef_getExtractsResource, int def, int res);
	BRAIIN_CB(float, UnitDef_getResourceExtractorRange, int def, int res);
	BRAIIN_CB(float, UnitDef_getWindResourceGenerator, int def, int res);
	BRAIIN_CB(float, UnitDef_getTidalResourceGenerator, int def, int res);
	BRAIIN_CB(float, UnitDef_getStorage, int def, int res);
	BRAIIN_CB(float, UnitDef_getBuildTime, int def);
	BRAIIN_CB(float, UnitDef_getAutoHeal, int def);
	BRAIIN_CB(float, UnitDef_getIdleAutoHeal, int def);
	BRAIIN_CB(int, UnitDef_getIdleTime, int def);
	BRAIIN_CB(float, UnitDef_getPower, int def);
	BRAIIN_CB(float, UnitDef_getHealth, int def);
	BRAIIN_CB(int, UnitDef_getCategory, int def);
	BRAIIN_CB(float, UnitDef_getSpeed, int def);
	BRAIIN_CB(float, UnitDef_getTurnRate, int def);
	BRAIIN_CB(bool, UnitDef_isTurnInPlace, int def);
	BRAIIN_CB(float, UnitDef_getTurnInPlaceDistance, int def);
	BRAIIN_CB(float, UnitDef_getTurnInPlaceSpeedLimit, int def);
	BRAIIN_CB(bool, UnitDef_isUpright, int def);
	BRAIIN_CB(bool, UnitDef_isCollide, int def);
	BRAIIN_CB(float, UnitDef_getLosRadius, int def);
	BRAIIN_CB(float, UnitDef_getAirLosRadius, int def);
	BRAIIN_CB(float, UnitDef_getLosHeight, int def);
	BRAIIN_CB(int, UnitDef_getRadarRadius, int def);
	BRAIIN_CB(int, UnitDef_getSonarRadius, int def);
	BRAIIN_CB(int, UnitDef_getJammerRadius, int def);
	BRAIIN_CB(int, UnitDef_getSonarJamRadius, int def);
	BRAIIN_CB(int, UnitDef_getSeismicRadius, int def);
	BRAIIN_CB(float, UnitDef_getSeismicSignature, int def);
	BRAIIN_CB(bool, UnitDef_isStealth, int def);
	BRAIIN_CB(bool, UnitDef_isSonarStealth, int def);
	BRAIIN_CB(bool, UnitDef_isBuildRange3D, int def);
	BRAIIN_CB(float, UnitDef_getBuildDistance, int def);
	BRAIIN_CB(float, UnitDef_getBuildSpeed, int def);
	BRAIIN_CB(float, UnitDef_getReclaimSpeed, int def);
	BRAIIN_CB(float, UnitDef_getRepairSpeed, int def);
	BRAIIN_CB(float, UnitDef_getMaxRepairSpeed, int def);
	BRAIIN_CB(float, UnitDef_getResurrectSpeed, int def);
	BRAIIN_CB(float, UnitDef_getCaptureSpeed, int def);
	BRAIIN_CB(float, UnitDef_getTerraformSpeed, int def);
	BRAIIN_CB(float, UnitDef_getMass, int def);
	BRAIIN_CB(bool, UnitDef_isPushResistant, int def);
	BRAIIN_CB(bool, UnitDef_isStrafeToAttack, int def);
	BRAIIN_CB(float, UnitDef_getMinCollisionSpeed, int def);
	BRAIIN_CB(float, UnitDef_getSlideTolerance, int def);
	BRAIIN_CB(float, UnitDef_getMaxHeightDif, int def);
	BRAIIN_CB(float, UnitDef_getMinWaterDepth, int def);
	BRAIIN_CB(float, UnitDef_getWaterline, int def);
	BRAIIN_CB(float, UnitDef_getMaxWaterDepth, int def);
	BRAIIN_CB(float, UnitDef_getArmoredMultiple, int def);
	BRAIIN_CB(int, UnitDef_getArmorType, int def);
	BRAIIN_CB(int, UnitDef_FlankingBonus_getMode, int def);
	BRAIIN_CB(void, UnitDef_FlankingBonus_getDir, int def, float* out);
	BRAIIN_CB(float, UnitDef_FlankingBonus_getMax, int def);
	BRAIIN_CB(float, UnitDef_FlankingBonus_getMin, int def);
	BRAIIN_CB(float, UnitDef_FlankingBonus_getMobilityAdd, int def);
	BRAIIN_CB(float, UnitDef_getMaxWeaponRange, int def);
	BRAIIN_CB(const char*, UnitDef_getTooltip, int def);
	BRAIIN_CB(const char*, UnitDef_getWreckName, int def);
	BRAIIN_CB(int, UnitDef_getDeathExplosion, int def);
	BRAIIN_CB(int, UnitDef_getSelfDExplosion, int def);
	BRAIIN_CB(const char*, UnitDef_getCategoryString, int def);
	BRAIIN_CB(bool, UnitDef_isAbleToSelfD, int def);
	BRAIIN_CB(int, UnitDef_getSelfDCountdown, int def);
	BRAIIN_CB(bool, UnitDef_isAbleToSubmerge, int def);
	BRAIIN_CB(bool, UnitDef_isAbleToFly, int def);
	BRAIIN_CB(bool, UnitDef_isAbleToMove, int def);
	BRAIIN_CB(bool, UnitDef_isAbleToHover, int def);
	BRAIIN_CB(bool, UnitDef_isFloater, int def);
	BRAIIN_CB(bool, UnitDef_isBuilder, int def);
	BRAIIN_CB(bool, UnitDef_isActivateWhenBuilt, int def);
	BRAIIN_CB(bool, UnitDef_isOnOffable, int def);
	BRAIIN_CB(bool, UnitDef_isFullHealthFactory, int def);
	BRAIIN_CB(bool, UnitDef_isFactoryHeadingTakeoff, int def);
	BRAIIN_CB(bool, UnitDef_isReclaimable, int def);
	BRAIIN_CB(bool, UnitDef_isCapturable, int def);
	BRAIIN_CB(bool, UnitDef_isAbleToRestore, int def);
	BRAIIN_CB(bool, UnitDef_isAbleToRepair, int def);
	BRAIIN_CB(bool, UnitDef_isAbleToSelfRepair, int def);
	BRAIIN_CB(bool, UnitDef_isAbleToReclaim, int def);
	BRAIIN_CB(bool, UnitDef_isAbleToAttack, int def);
	BRAIIN_CB(bool, UnitDef_isAbleToPatrol, int def);
	BRAIIN_CB(bool, UnitDef_isAbleToFight, int def);
	BRAIIN_CB(bool, UnitDef_isAbleToGuard, int def);
	BRAIIN_CB(bool, UnitDef_isAbleToAssist, int def);
	BRAIIN_CB(bool, UnitDef_isAssistable, int def);
	BRAIIN_CB(bool, UnitDef_isAbleToRepeat, int def);
	BRAIIN_CB(bool, UnitDef_isAbleToFireControl, int def);
	BRAIIN_CB(int, UnitDef_getFireState, int def);
	BRAIIN_CB(int, UnitDef_getMoveState, int def);
	BRAIIN_CB(float, UnitDef_getWingDrag, int def);
	BRAIIN_CB(float, UnitDef_getWingAngle, int def);
	BRAIIN_CB(float, UnitDef_getFrontToSpeed, int def);
	BRAIIN_CB(float, UnitDef_getSpeedToFront, int def);
	BRAIIN_CB(float, UnitDef_getMyGravity, int def);
	BRAIIN_CB(float, UnitDef_getMaxBank, int def);
	BRAIIN_CB(float, UnitDef_getMaxPitch, int def);
	BRAIIN_CB(float, UnitDef_getTurnRadius, int def);
	BRAIIN_CB(float, UnitDef_getWantedHeight, int def);
	BRAIIN_CB(float, UnitDef_getVerticalSpeed, int def);
	BRAIIN_CB(bool, UnitDef_isHoverAttack, int def);
	BRAIIN_CB(bool, UnitDef_isAirStrafe, int def);
	BRAIIN_CB(float, UnitDef_getDlHoverFactor, int def);
	BRAIIN_CB(float, UnitDef_getMaxAcceleration, int def);
	BRAIIN_CB(float, UnitDef_getMaxDeceleration, int def);
	BRAIIN_CB(float, UnitDef_getMaxAileron, int def);
	BRAIIN_CB(float, UnitDef_getMaxElevator, int def);
	BRAIIN_CB(float, UnitDef_getMaxRudder, int def);
	BRAIIN_CB(int, UnitDef_getYardMap, int def, int facing, short* cells, int max);
	BRAIIN_CB(int, UnitDef_getXSize, int def);
	BRAIIN_CB(int, UnitDef_getZSize, int def);
	BRAIIN_CB(float, UnitDef_getLoadingRadius, int def);
	BRAIIN_CB(float, UnitDef_getUnloadSpread, int def);
	BRAIIN_CB(int, UnitDef_getTransportCapacity, int def);
	BRAIIN_CB(int, UnitDef_getTransportSize, int def);
	BRAIIN_CB(int, UnitDef_getMinTransportSize, int def);
	BRAIIN_CB(bool, UnitDef_isAirBase, int def);
	BRAIIN_CB(bool, UnitDef_isFirePlatform, int def);
	BRAIIN_CB(float, UnitDef_getTransportMass, int def);
	BRAIIN_CB(float, UnitDef_getMinTransportMass, int def);
	BRAIIN_CB(bool, UnitDef_isHoldSteady, int def);
	BRAIIN_CB(bool, UnitDef_isReleaseHeld, int def);
	BRAIIN_CB(bool, UnitDef_isNotTransportable, int def);
	BRAIIN_CB(bool, UnitDef_isTransportByEnemy, int def);
	BRAIIN_CB(int, UnitDef_getTransportUnloadMethod, int def);
	BRAIIN_CB(float, UnitDef_getFallSpeed, int def);
	BRAIIN_CB(float, UnitDef_getUnitFallSpeed, int def);
	BRAIIN_CB(bool, UnitDef_isAbleToCloak, int def);
	BRAIIN_CB(bool, UnitDef_isStartCloaked, int def);
	BRAIIN_CB(float, UnitDef_getCloakCost, int def);
	BRAIIN_CB(float, UnitDef_getCloakCostMoving, int def);
	BRAIIN_CB(float, UnitDef_getDecloakDistance, int def);
	BRAIIN_CB(bool, UnitDef_isDecloakSpherical, int def);
	BRAIIN_CB(bool, UnitDef_isDecloakOnFire, int def);
	BRAIIN_CB(bool, UnitDef_isAbleToKamikaze, int def);
	BRAIIN_CB(float, UnitDef_getKamikazeDist, int def);
	BRAIIN_CB(bool, UnitDef_isTargetingFacility, int def);
	BRAIIN_CB(bool, UnitDef_canManualFire, int def);
	BRAIIN_CB(bool, UnitDef_isNeedGeo, int def);
	BRAIIN_CB(bool, UnitDef_isFeature, int def);
	BRAIIN_CB(bool, UnitDef_isHideDamage, int def);
	BRAIIN_CB(bool, UnitDef_isShowPlayerName, int def);
	BRAIIN_CB(bool, UnitDef_isAbleToResurrect, int def);
	BRAIIN_CB(bool, UnitDef_isAbleToCapture, int def);
	BRAIIN_CB(int, UnitDef_getHighTrajectoryType, int def);
	BRAIIN_CB(int, UnitDef_getNoChaseCategory, int def);
	BRAIIN_CB(bool, UnitDef_isAbleToDropFlare, int def);
	BRAIIN_CB(float, UnitDef_getFlareReloadTime, int def);
	BRAIIN_CB(float, UnitDef_getFlareEfficiency, int def);
	BRAIIN_CB(float, UnitDef_getFlareDelay, int def);
	BRAIIN_CB(void, UnitDef_getFlareDropVector, int def, float* out);
	BRAIIN_CB(int, UnitDef_getFlareTime, int def);
	BRAIIN_CB(int, UnitDef_getFlareSalvoSize, int def);
	BRAIIN_CB(int, UnitDef_getFlareSalvoDelay, int def);
	BRAIIN_CB(bool, UnitDef_isAbleToLoopbackAttack, int def);
	BRAIIN_CB(bool, UnitDef_isLevelGround, int def);
	BRAIIN_CB(int, UnitDef_getMaxThisUnit, int def);
	BRAIIN_CB(int, UnitDef_getDecoyDef, int def);
	BRAIIN_CB(bool, UnitDef_isDontLand, int def);
	BRAIIN_CB(int, UnitDef_getShieldDef, int def);
	BRAIIN_CB(int, UnitDef_getStockpileDef, int def);
	BRAIIN_CB(int, UnitDef_getBuildOptions, int def, int* ids, int max);
	BRAIIN_CB(int, UnitDef_getCustomParams, int def, const char** keys, const char** values);
	/* movement class (only for mobile units: check isMoveDataAvailable first) */
	BRAIIN_CB(bool, UnitDef_isMoveDataAvailable, int def);
	BRAIIN_CB(int, UnitDef_MoveData_getXSize, int def);
	BRAIIN_CB(int, UnitDef_MoveData_getZSize, int def);
	BRAIIN_CB(float, UnitDef_MoveData_getDepth, int def);
	BRAIIN_CB(float, UnitDef_MoveData_getMaxSlope, int def);
	BRAIIN_CB(float, UnitDef_MoveData_getSlopeMod, int def);
	BRAIIN_CB(float, UnitDef_MoveData_getDepthMod, int def, float height);
	BRAIIN_CB(int, UnitDef_MoveData_getPathType, int def);
	BRAIIN_CB(float, UnitDef_MoveData_getCrushStrength, int def);
	BRAIIN_CB(int, UnitDef_MoveData_getSpeedModClass, int def);
	BRAIIN_CB(int, UnitDef_MoveData_getTerrainClass, int def);
	BRAIIN_CB(bool, UnitDef_MoveData_getFollowGround, int def);
	BRAIIN_CB(bool, UnitDef_MoveData_isSubMarine, int def);
	BRAIIN_CB(const char*, UnitDef_MoveData_getName, int def);
	/* weapon mounts */
	BRAIIN_CB(int, UnitDef_getWeaponMounts, int def);
	BRAIIN_CB(const char*, UnitDef_WeaponMount_getName, int def, int mount);
	BRAIIN_CB(int, UnitDef_WeaponMount_getWeaponDef, int def, int mount);
	BRAIIN_CB(int, UnitDef_WeaponMount_getSlavedTo, int def, int mount);
	BRAIIN_CB(void, UnitDef_WeaponMount_getMainDir, int def, int mount, float* out);
	BRAIIN_CB(float, UnitDef_WeaponMount_getMaxAngleDif, int def, int mount);
	BRAIIN_CB(int, UnitDef_WeaponMount_getBadTargetCategory, int def, int mount);
	BRAIIN_CB(int, UnitDef_WeaponMount_getOnlyTargetCategory, int def, int mount);

	/* ---- units: lists ---- */
	BRAIIN_CB(int, Unit_getLimit);
	BRAIIN_CB(int, Unit_getMax);
	BRAIIN_CB(int, getEnemyUnits, int* ids, int max);
	BRAIIN_CB(int, getEnemyUnitsIn, float* pos, float radius, int* ids, int max);
	BRAIIN_CB(int, getEnemyUnitsInRadarAndLos, int* ids, int max);
	BRAIIN_CB(int, getFriendlyUnits, int* ids, int max);
	BRAIIN_CB(int, getFriendlyUnitsIn, float* pos, float radius, int* ids, int max);
	BRAIIN_CB(int, getNeutralUnits, int* ids, int max);
	BRAIIN_CB(int, getNeutralUnitsIn, float* pos, float radius, int* ids, int max);
	BRAIIN_CB(int, getTeamUnits, int* ids, int max);
	BRAIIN_CB(int, getSelectedUnits, int* ids, int max);

	/* ---- units: one unit ---- */
	BRAIIN_CB(int, Unit_getDef, int unit);
	BRAIIN_CB(float, Unit_getRulesParamFloat, int unit, const char* param, float fallback);
	BRAIIN_CB(const char*, Unit_getRulesParamString, int unit, const char* param, const char* fallback);
	BRAIIN_CB(int, Unit_getTeam, int unit);
	BRAIIN_CB(int, Unit_getAllyTeam, int unit);
	BRAIIN_CB(int, Unit_getStockpile, int unit);
	BRAIIN_CB(int, Unit_getStockpileQueued, int unit);
	BRAIIN_CB(float, Unit_getMaxSpeed, int unit);
	BRAIIN_CB(float, Unit_getMaxRange, int unit);
	BRAIIN_CB(float, Unit_getMaxHealth, int unit);
	BRAIIN_CB(float, Unit_getExperience, int unit);
	BRAIIN_CB(int, Unit_getGroup, int unit);
	BRAIIN_CB(int, Unit_getCurrentCommands, int unit);
	BRAIIN_CB(int, Unit_CurrentCommand_getType, int unit);
	BRAIIN_CB(int, Unit_CurrentCommand_getId, int unit, int cmd);
	BRAIIN_CB(short, Unit_CurrentCommand_getOptions, int unit, int cmd);
	BRAIIN_CB(int, Unit_CurrentCommand_getTag, int unit, int cmd);
	BRAIIN_CB(int, Unit_CurrentCommand_getTimeOut, int unit, int cmd);
	BRAIIN_CB(int, Unit_CurrentCommand_getParams, int unit, int cmd, float* params, int max);
	BRAIIN_CB(int, Unit_getSupportedCommands, int unit);
	BRAIIN_CB(int, Unit_SupportedCommand_getId, int unit, int cmd);
	BRAIIN_CB(const char*, Unit_SupportedCommand_getName, int unit, int cmd);
	BRAIIN_CB(const char*, Unit_SupportedCommand_getToolTip, int unit, int cmd);
	BRAIIN_CB(bool, Unit_SupportedCommand_isShowUnique, int unit, int cmd);
	BRAIIN_CB(bool, Unit_SupportedCommand_isDisabled, int unit, int cmd);
	BRAIIN_CB(int, Unit_SupportedCommand_getParams, int unit, int cmd, const char** params, int max);
	BRAIIN_CB(float, Unit_getHealth, int unit);
	BRAIIN_CB(float, Unit_getParalyzeDamage, int unit);
	BRAIIN_CB(float, Unit_getCaptureProgress, int unit);
	BRAIIN_CB(float, Unit_getBuildProgress, int unit);
	BRAIIN_CB(float, Unit_getSpeed, int unit);
	BRAIIN_CB(float, Unit_getPower, int unit);
	BRAIIN_CB(float, Unit_getResourceUse, int unit, int res);
	BRAIIN_CB(float, Unit_getResourceMake, int unit, int res);
	BRAIIN_CB(void, Unit_getPos, int unit, float* out);
	BRAIIN_CB(void, Unit_getVel, int unit, float* out);
	BRAIIN_CB(bool, Unit_isActivated, int unit);
	BRAIIN_CB(bool, Unit_isBeingBuilt, int unit);
	BRAIIN_CB(bool, Unit_isCloaked, int unit);
	BRAIIN_CB(bool, Unit_isParalyzed, int unit);
	BRAIIN_CB(bool, Unit_isNeutral, int unit);
	BRAIIN_CB(int, Unit_getBuildingFacing, int unit);
	BRAIIN_CB(int, Unit_getLastUserOrderFrame, int unit);
	BRAIIN_CB(int, Unit_getWeapons, int unit);
	BRAIIN_CB(int, Unit_getWeapon, int unit, int mount);

	/* ---- teams ---- */
	BRAIIN_CB(bool, Team_hasAIController, int team);
	BRAIIN_CB(int, getEnemyTeams, int* ids, int max);
	BRAIIN_CB(int, getAllyTeams, int* ids, int max);
	BRAIIN_CB(float, Team_getRulesParamFloat, int team, const char* param, float fallback);
	BRAIIN_CB(const char*, Team_getRulesParamString, int team, const char* param, const char* fallback);

	/* ---- groups ---- */
	BRAIIN_CB(int, getGroups, int* ids, int max);
	BRAIIN_CB(int, Group_getSupportedCommands, int group);
	BRAIIN_CB(int, Group_SupportedCommand_getId, int group, int cmd);
	BRAIIN_CB(const char*, Group_SupportedCommand_getName, int group, int cmd);
	BRAIIN_CB(const char*, Group_SupportedCommand_getToolTip, int group, int cmd);
	BRAIIN_CB(bool, Group_SupportedCommand_isShowUnique, int group, int cmd);
	BRAIIN_CB(bool, Group_SupportedCommand_isDisabled, int group, int cmd);
	BRAIIN_CB(int, Group_SupportedCommand_getParams, int group, int cmd, const char** params, int max);
	BRAIIN_CB(int, Group_OrderPreview_getId, int group);
	BRAIIN_CB(short, Group_OrderPreview_getOptions, int group);
	BRAIIN_CB(int, Group_OrderPreview_getTag, int group);
	BRAIIN_CB(int, Group_OrderPreview_getTimeOut, int group);
	BRAIIN_CB(int, Group_OrderPreview_getParams, int group, float* params, int max);
	BRAIIN_CB(bool, Group_isSelected, int group);

	/* ---- the game archive ("mod") and its rules ---- */
	BRAIIN_CB(const char*, Mod_getFileName);
	BRAIIN_CB(int, Mod_getHash);
	BRAIIN_CB(const char*, Mod_getHumanName);
	BRAIIN_CB(const char*, Mod_getShortName);
	BRAIIN_CB(const char*, Mod_getVersion);
	BRAIIN_CB(const char*, Mod_getMutator);
	BRAIIN_CB(const char*, Mod_getDescription);
	BRAIIN_CB(bool, Mod_getConstructionDecay);
	BRAIIN_CB(int, Mod_getConstructionDecayTime);
	BRAIIN_CB(float, Mod_getConstructionDecaySpeed);
	BRAIIN_CB(int, Mod_getMultiReclaim);
	BRAIIN_CB(int, Mod_getReclaimMethod);
	BRAIIN_CB(int, Mod_getReclaimUnitMethod);
	BRAIIN_CB(float, Mod_getReclaimUnitEnergyCostFactor);
	BRAIIN_CB(float, Mod_getReclaimUnitEfficiency);
	BRAIIN_CB(float, Mod_getReclaimFeatureEnergyCostFactor);
	BRAIIN_CB(bool, Mod_getReclaimAllowEnemies);
	BRAIIN_CB(bool, Mod_getReclaimAllowAllies);
	BRAIIN_CB(float, Mod_getRepairEnergyCostFactor);
	BRAIIN_CB(float, Mod_getResurrectEnergyCostFactor);
	BRAIIN_CB(float, Mod_getCaptureEnergyCostFactor);
	BRAIIN_CB(int, Mod_getTransportGround);
	BRAIIN_CB(int, Mod_getTransportHover);
	BRAIIN_CB(int, Mod_getTransportShip);
	BRAIIN_CB(int, Mod_getTransportAir);
	BRAIIN_CB(int, Mod_getFireAtKilled);
	BRAIIN_CB(int, Mod_getFireAtCrashing);
	BRAIIN_CB(int, Mod_getFlankingBonusModeDefault);
	BRAIIN_CB(int, Mod_getLosMipLevel);
	BRAIIN_CB(int, Mod_getAirMipLevel);
	BRAIIN_CB(int, Mod_getRadarMipLevel);
	BRAIIN_CB(bool, Mod_getRequireSonarUnderWater);

	/* ---- the map; sizes in map squares (8 elmos each), positions in elmos ---- */
	BRAIIN_CB(int, Map_getChecksum);
	BRAIIN_CB(void, Map_getStartPos, float* out);
	BRAIIN_CB(void, Map_getMousePos, float* out);
	BRAIIN_CB(bool, Map_isPosInCamera, float* pos, float radius);
	BRAIIN_CB(int, Map_getWidth);
	BRAIIN_CB(int, Map_getHeight);
	BRAIIN_CB(int, Map_getHeightMap, float* heights, int max);
	BRAIIN_CB(int, Map_getCornersHeightMap, float* heights, int max);
	BRAIIN_CB(float, Map_getMinHeight);
	BRAIIN_CB(float, Map_getMaxHeight);
	BRAIIN_CB(int, Map_getSlopeMap, float* slopes, int max);
	BRAIIN_CB(int, Map_getLosMap, int* cells, int max);
	BRAIIN_CB(int, Map_getAirLosMap, int* cells, int max);
	BRAIIN_CB(int, Map_getRadarMap, int* cells, int max);
	BRAIIN_CB(int, Map_getSonarMap, int* cells, int max);
	BRAIIN_CB(int, Map_getSeismicMap, int* cells, int max);
	BRAIIN_CB(int, Map_getJammerMap, int* cells, int max);
	BRAIIN_CB(int, Map_getSonarJammerMap, int* cells, int max);
	BRAIIN_CB(int, Map_getResourceMapRaw, int res, short* cells, int max);
	/* spots: 3 floats per spot; max and the result count floats, not spots */
	BRAIIN_CB(int, Map_getResourceMapSpotsPositions, int res, float* spots, int max);
	BRAIIN_CB(float, Map_getResourceMapSpotsAverageIncome, int res);
	BRAIIN_CB(void, Map_getResourceMapSpotsNearest, int res, float* pos, float* out);
	BRAIIN_CB(int, Map_getHash);
	BRAIIN_CB(const char*, Map_getName);
	BRAIIN_CB(const char*, Map_getHumanName);
	BRAIIN_CB(float, Map_getElevationAt, float x, float z);
	BRAIIN_CB(float, Map_getMaxResource, int res);
	BRAIIN_CB(float, Map_getExtractorRadius, int res);
	BRAIIN_CB(float, Map_getMinWind);
	BRAIIN_CB(float, Map_getMaxWind);
	BRAIIN_CB(float, Map_getCurWind);
	BRAIIN_CB(float, Map_getTidalStrength);
	BRAIIN_CB(float, Map_getGravity);
	BRAIIN_CB(float, Map_getWaterDamage);
	BRAIIN_CB(bool, Map_isDeformable);
	BRAIIN_CB(float, Map_getHardness);
	BRAIIN_CB(int, Map_getHardnessModMap, float* mods, int max);
	BRAIIN_CB(int, Map_getSpeedModMap, int speed_mod_class, float* mods, int max);
	BRAIIN_CB(int, Map_getPoints, bool with_allies);
	BRAIIN_CB(void, Map_Point_getPosition, int point, float* out);
	BRAIIN_CB(void, Map_Point_getColor, int point, short* color);
	BRAIIN_CB(const char*, Map_Point_getLabel, int point);
	BRAIIN_CB(int, Map_getLines, bool with_allies);
	BRAIIN_CB(void, Map_Line_getFirstPosition, int line, float* out);
	BRAIIN_CB(void, Map_Line_getSecondPosition, int line, float* out);
	BRAIIN_CB(void, Map_Line_getColor, int line, short* color);
	BRAIIN_CB(bool, Map_isPossibleToBuildAt, int def, float* pos, int facing);
	/* out is (-1, 0, 0) when no site is found */
	BRAIIN_CB(void, Map_findClosestBuildSite, int def, float* pos, float radius, int min_dist, int facing, float* out);

	/* ---- feature defs and features (wrecks, trees, rocks) ---- */
	BRAIIN_CB(int, getFeatureDefs, int* ids, int max);
	BRAIIN_CB(const char*, FeatureDef_getName, int fdef);
	BRAIIN_CB(const char*, FeatureDef_getDescription, int fdef);
	BRAIIN_CB(float, FeatureDef_getContainedResource, int fdef, int res);
	BRAIIN_CB(float, FeatureDef_getMaxHealth, int fdef);
	BRAIIN_CB(float, FeatureDef_getReclaimTime, int fdef);
	BRAIIN_CB(float, FeatureDef_getMass, int fdef);
	BRAIIN_CB(bool, FeatureDef_isUpright, int fdef);
	BRAIIN_CB(int, FeatureDef_getDrawType, int fdef);
	BRAIIN_CB(const char*, FeatureDef_getModelName, int fdef);
	BRAIIN_CB(int, FeatureDef_getResurrectable, int fdef);
	BRAIIN_CB(int, FeatureDef_getSmokeTime, int fdef);
	BRAIIN_CB(bool, FeatureDef_isDestructable, int fdef);
	BRAIIN_CB(bool, FeatureDef_isReclaimable, int fdef);
	BRAIIN_CB(bool, FeatureDef_isBlocking, int fdef);
	BRAIIN_CB(bool, FeatureDef_isBurnable, int fdef);
	BRAIIN_CB(bool, FeatureDef_isFloating, int fdef);
	BRAIIN_CB(bool, FeatureDef_isNoSelect, int fdef);
	BRAIIN_CB(bool, FeatureDef_isGeoThermal, int fdef);
	BRAIIN_CB(int, FeatureDef_getXSize, int fdef);
	BRAIIN_CB(int, FeatureDef_getZSize, int fdef);
	BRAIIN_CB(int, FeatureDef_getCustomParams, int fdef, const char** keys, const char** values);
	BRAIIN_CB(int, getFeatures, int* ids, int max);
	BRAIIN_CB(int, getFeaturesIn, float* pos, float radius, int* ids, int max);
	BRAIIN_CB(int, Feature_getDef, int feature);
	BRAIIN_CB(float, Feature_getHealth, int feature);
	BRAIIN_CB(float, Feature_getReclaimLeft, int feature);
	BRAIIN_CB(void, Feature_getPosition, int feature, float* out);
	BRAIIN_CB(float, Feature_getRulesParamFloat, int feature, const char* param, float fallback);
	BRAIIN_CB(const char*, Feature_getRulesParamString, int feature, const char* param, const char* fallback);

	/* ---- weapon defs ---- */
	BRAIIN_CB(int, getWeaponDefs);
	BRAIIN_CB(int, getWeaponDefByName, const char* name);
	BRAIIN_CB(const char*, WeaponDef_getName, int wdef);
	BRAIIN_CB(const char*, WeaponDef_getType, int wdef);
	BRAIIN_CB(const char*, WeaponDef_getDescription, int wdef);
	BRAIIN_CB(float, WeaponDef_getRange, int wdef);
	BRAIIN_CB(float, WeaponDef_getHeightMod, int wdef);
	BRAIIN_CB(float, WeaponDef_getAccuracy, int wdef);
	BRAIIN_CB(float, WeaponDef_getSprayAngle, int wdef);
	BRAIIN_CB(float, WeaponDef_getMovingAccuracy, int wdef);
	BRAIIN_CB(float, WeaponDef_getTargetMoveError, int wdef);
	BRAIIN_CB(float, WeaponDef_getLeadLimit, int wdef);
	BRAIIN_CB(float, WeaponDef_getLeadBonus, int wdef);
	BRAIIN_CB(float, WeaponDef_getPredictBoost, int wdef);
	BRAIIN_CB(int, WeaponDef_getNumDamageTypes);
	BRAIIN_CB(int, WeaponDef_Damage_getParalyzeDamageTime, int wdef);
	BRAIIN_CB(float, WeaponDef_Damage_getImpulseFactor, int wdef);
	BRAIIN_CB(float, WeaponDef_Damage_getImpulseBoost, int wdef);
	BRAIIN_CB(float, WeaponDef_Damage_getCraterMult, int wdef);
	BRAIIN_CB(float, WeaponDef_Damage_getCraterBoost, int wdef);
	/* damage per armor type; types[0] is the default armor */
	BRAIIN_CB(int, WeaponDef_Damage_getTypes, int wdef, float* types, int max);
	BRAIIN_CB(float, WeaponDef_getAreaOfEffect, int wdef);
	BRAIIN_CB(bool, WeaponDef_isNoSelfDamage, int wdef);
	BRAIIN_CB(float, WeaponDef_getFireStarter, int wdef);
	BRAIIN_CB(float, WeaponDef_getEdgeEffectiveness, int wdef);
	BRAIIN_CB(float, WeaponDef_getSize, int wdef);
	BRAIIN_CB(float, WeaponDef_getSizeGrowth, int wdef);
	BRAIIN_CB(float, WeaponDef_getCollisionSize, int wdef);
	BRAIIN_CB(int, WeaponDef_getSalvoSize, int wdef);
	BRAIIN_CB(float, WeaponDef_getSalvoDelay, int wdef);
	BRAIIN_CB(float, WeaponDef_getReload, int wdef);
	BRAIIN_CB(float, WeaponDef_getBeamTime, int wdef);
	BRAIIN_CB(bool, WeaponDef_isBeamBurst, int wdef);
	BRAIIN_CB(bool, WeaponDef_isWaterBounce, int wdef);
	BRAIIN_CB(bool, WeaponDef_isGroundBounce, int wdef);
	BRAIIN_CB(float, WeaponDef_getBounceRebound, int wdef);
	BRAIIN_CB(float, WeaponDef_getBounceSlip, int wdef);
	BRAIIN_CB(int, WeaponDef_getNumBounce, int wdef);
	BRAIIN_CB(float, WeaponDef_getMaxAngle, int wdef);
	BRAIIN_CB(float, WeaponDef_getUpTime, int wdef);
	BRAIIN_CB(int, WeaponDef_getFlightTime, int wdef);
	BRAIIN_CB(float, WeaponDef_getCost, int wdef, int res);
	BRAIIN_CB(int, WeaponDef_getProjectilesPerShot, int wdef);
	BRAIIN_CB(bool, WeaponDef_isTurret, int wdef);
	BRAIIN_CB(bool, WeaponDef_isOnlyForward, int wdef);
	BRAIIN_CB(bool, WeaponDef_isFixedLauncher, int wdef);
	BRAIIN_CB(bool, WeaponDef_isWaterWeapon, int wdef);
	BRAIIN_CB(bool, WeaponDef_isFireSubmersed, int wdef);
	BRAIIN_CB(bool, WeaponDef_isSubMissile, int wdef);
	BRAIIN_CB(bool, WeaponDef_isTracks, int wdef);
	BRAIIN_CB(bool, WeaponDef_isDropped, int wdef);
	BRAIIN_CB(bool, WeaponDef_isParalyzer, int wdef);
	BRAIIN_CB(bool, WeaponDef_isImpactOnly, int wdef);
	BRAIIN_CB(bool, WeaponDef_isNoAutoTarget, int wdef);
	BRAIIN_CB(bool, WeaponDef_isManualFire, int wdef);
	BRAIIN_CB(int, WeaponDef_getInterceptor, int wdef);
	BRAIIN_CB(int, WeaponDef_getTargetable, int wdef);
	BRAIIN_CB(bool, WeaponDef_isStockpileable, int wdef);
	BRAIIN_CB(float, WeaponDef_getCoverageRange, int wdef);
	BRAIIN_CB(float, WeaponDef_getStockpileTime, int wdef);
	BRAIIN_CB(float, WeaponDef_getIntensity, int wdef);
	BRAIIN_CB(float, WeaponDef_getDuration, int wdef);
	BRAIIN_CB(float, WeaponDef_getFalloffRate, int wdef);
	BRAIIN_CB(bool, WeaponDef_isSoundTrigger, int wdef);
	BRAIIN_CB(bool, WeaponDef_isSelfExplode, int wdef);
	BRAIIN_CB(bool, WeaponDef_isGravityAffected, int wdef);
	BRAIIN_CB(int, WeaponDef_getHighTrajectory, int wdef);
	BRAIIN_CB(float, WeaponDef_getMyGravity, int wdef);
	BRAIIN_CB(bool, WeaponDef_isNoExplode, int wdef);
	BRAIIN_CB(float, WeaponDef_getStartVelocity, int wdef);
	BRAIIN_CB(float, WeaponDef_getWeaponAcceleration, int wdef);
	BRAIIN_CB(float, WeaponDef_getTurnRate, int wdef);
	BRAIIN_CB(float, WeaponDef_getMaxVelocity, int wdef);
	BRAIIN_CB(float, WeaponDef_getProjectileSpeed, int wdef);
	BRAIIN_CB(float, WeaponDef_getExplosionSpeed, int wdef);
	BRAIIN_CB(int, WeaponDef_getOnlyTargetCategory, int wdef);
	BRAIIN_CB(float, WeaponDef_getWobble, int wdef);
	BRAIIN_CB(float, WeaponDef_getDance, int wdef);
	BRAIIN_CB(float, WeaponDef_getTrajectoryHeight, int wdef);
	BRAIIN_CB(bool, WeaponDef_isLargeBeamLaser, int wdef);
	BRAIIN_CB(bool, WeaponDef_isShield, int wdef);
	BRAIIN_CB(bool, WeaponDef_isShieldRepulser, int wdef);
	BRAIIN_CB(bool, WeaponDef_isSmartShield, int wdef);
	BRAIIN_CB(bool, WeaponDef_isExteriorShield, int wdef);
	BRAIIN_CB(bool, WeaponDef_isVisibleShield, int wdef);
	BRAIIN_CB(bool, WeaponDef_isVisibleShieldRepulse, int wdef);
	BRAIIN_CB(int, WeaponDef_getVisibleShieldHitFrames, int wdef);
	BRAIIN_CB(float, WeaponDef_Shield_getResourceUse, int wdef, int res);
	BRAIIN_CB(float, WeaponDef_Shield_getRadius, int wdef);
	BRAIIN_CB(float, WeaponDef_Shield_getForce, int wdef);
	BRAIIN_CB(float, WeaponDef_Shield_getMaxSpeed, int wdef);
	BRAIIN_CB(float, WeaponDef_Shield_getPower, int wdef);
	BRAIIN_CB(float, WeaponDef_Shield_getPowerRegen, int wdef);
	BRAIIN_CB(float, WeaponDef_Shield_getPowerRegenResource, int wdef, int res);
	BRAIIN_CB(float, WeaponDef_Shield_getStartingPower, int wdef);
	BRAIIN_CB(int, WeaponDef_Shield_getRechargeDelay, int wdef);
	BRAIIN_CB(int, WeaponDef_Shield_getInterceptType, int wdef);
	BRAIIN_CB(int, WeaponDef_getInterceptedByShieldType, int wdef);
	BRAIIN_CB(bool, WeaponDef_isAvoidFriendly, int wdef);
	BRAIIN_CB(bool, WeaponDef_isAvoidFeature, int wdef);
	BRAIIN_CB(bool, WeaponDef_isAvoidNeutral, int wdef);
	BRAIIN_CB(float, WeaponDef_getTargetBorder, int wdef);
	BRAIIN_CB(float, WeaponDef_getCylinderTargetting, int wdef);
	BRAIIN_CB(float, WeaponDef_getMinIntensity, int wdef);
	BRAIIN_CB(float, WeaponDef_getHeightBoostFactor, int wdef);
	BRAIIN_CB(float, WeaponDef_getProximityPriority, int wdef);
	BRAIIN_CB(int, WeaponDef_getCollisionFlags, int wdef);
	BRAIIN_CB(bool, WeaponDef_isSweepFire, int wdef);
	BRAIIN_CB(bool, WeaponDef_isAbleToAttackGround, int wdef);
	BRAIIN_CB(float, WeaponDef_getCameraShake, int wdef);
	BRAIIN_CB(float, WeaponDef_getDynDamageExp, int wdef);
	BRAIIN_CB(float, WeaponDef_getDynDamageMin, int wdef);
	BRAIIN_CB(float, WeaponDef_getDynDamageRange, int wdef);
	BRAIIN_CB(bool, WeaponDef_isDynDamageInverted, int wdef);
	BRAIIN_CB(int, WeaponDef_getCustomParams, int wdef, const char** keys, const char** values);

	/* ---- a unit's weapons (mount = index below Unit_getWeapons) ---- */
	BRAIIN_CB(int, Unit_Weapon_getDef, int unit, int mount);
	BRAIIN_CB(int, Unit_Weapon_getReloadFrame, int unit, int mount);
	BRAIIN_CB(int, Unit_Weapon_getReloadTime, int unit, int mount);
	BRAIIN_CB(float, Unit_Weapon_getRange, int unit, int mount);
	BRAIIN_CB(bool, Unit_Weapon_isShieldEnabled, int unit, int mount);
	BRAIIN_CB(float, Unit_Weapon_getShieldPower, int unit, int mount);

	/* ---- debug drawing ---- */
	BRAIIN_CB(bool, Debug_GraphDrawer_isEnabled);
};

#undef BRAIIN_CB

#endif
