/* fmi_types.h: lockstep-fmi's own minimal declarations of the FMI 2.0 and FMI 3.0 C types
 * and co-simulation functions that its test FMUs (models.c, failing.c) implement.
 *
 * Written for these tests from the text of the standards (not a copy of the standards'
 * headers), for x86_64 Linux with a C99 compiler. Sections as numbered in the FMI 2.0.x and
 * 3.0.x documents (their titles are given too, should the numbering differ between
 * releases):
 *
 *   FMI 2.0.x (Functional Mock-up Interface for Model Exchange and Co-Simulation, 2.0):
 *     2.1.2  Platform dependent definitions (fmi2Real = double, fmi2Integer = int,
 *            fmi2Boolean = int, fmi2Char = char, fmi2String = const fmi2Char*,
 *            fmi2Byte = char, fmi2ValueReference = unsigned int, fmi2Component = void*,
 *            fmi2ComponentEnvironment = void*, fmi2FMUstate = void*)
 *     2.1.3  Status returned by functions (fmi2Status)
 *     2.1.4  Inquire platform and version number of header files
 *     2.1.5  Creation, destruction and logging of FMU instances (fmi2Instantiate,
 *            fmi2Type, fmi2CallbackFunctions, fmi2CallbackLogger)
 *     2.1.6  Initialization, termination, and resetting an FMU
 *     2.1.7  Getting and setting variable values
 *     2.1.8  Getting and setting the complete FMU state (incl. serialization)
 *     2.1.9  Getting partial derivatives
 *     4.2.1  Transfer of input / output values and parameters (Co-Simulation)
 *     4.2.2  Computation (fmi2DoStep, fmi2CancelStep)
 *     4.2.3  Retrieving status information from the slave (fmi2StatusKind)
 *
 *   FMI 3.0.x (Functional Mock-up Interface Specification 3.0):
 *     2.2.2  Platform dependent definitions (fmi3Float32/64, fmi3Int8..UInt64,
 *            fmi3Boolean = bool, fmi3Char, fmi3String, fmi3Byte, fmi3Binary, fmi3Clock = bool,
 *            fmi3ValueReference = uint32_t, fmi3Instance, fmi3InstanceEnvironment,
 *            fmi3FMUState = void*)
 *     2.2.3  Status returned by functions (fmi3Status)
 *     2.2.4  Inquire version number of header files (fmi3GetVersion)
 *     2.2.5  Creation, destruction and logging of FMU instances
 *            (fmi3InstantiateCoSimulation, fmi3LogMessageCallback,
 *            fmi3IntermediateUpdateCallback, fmi3FreeInstance, fmi3SetDebugLogging)
 *     2.2.6  Initialization, termination, and resetting an FMU
 *     2.2.7  Getting and setting variable values (fmi3Get/Set<Type>, with nValues)
 *     2.2.9  Getting and setting the complete FMU state (fmi3GetFMUState, ...,
 *            fmi3SerializedFMUStateSize, fmi3SerializeFMUState, fmi3DeserializeFMUState)
 *     4.2    Co-Simulation API (fmi3EnterStepMode, fmi3GetOutputDerivatives, fmi3DoStep)
 *   and, because an FMI 3.0 binary exports every function of the API whatever interface
 *   types it supports (importers such as FMPy resolve them all when loading it), also the
 *   rest: variable dependencies, partial derivatives, Configuration Mode, clocks
 *   (fmi3Get/SetClock, intervals, shifts), discrete states (chapter 2), the Model Exchange
 *   API (chapter 3) and the Scheduled Execution API (chapter 5). The test FMUs implement
 *   those as stubs that log and return fmi3Error (or NULL for the instantiate functions).
 *
 * FMI 2.0 importers resolve only the functions of the interface type they use, so for FMI 2.0
 * the common and the co-simulation functions are declared.
 *
 * Function names are the standard ones, unprefixed (fmi2..., fmi3...; no
 * FMI2_FUNCTION_PREFIX/FMI3_FUNCTION_PREFIX), and exported with default visibility
 * (FMI_EXPORT), so a binary built with -fvisibility=hidden exports exactly these. */
#ifndef LOCKSTEP_FMI_TYPES_H
#define LOCKSTEP_FMI_TYPES_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#if defined(__GNUC__) || defined(__clang__)
#define FMI_EXPORT __attribute__((visibility("default")))
#else
#define FMI_EXPORT
#endif

/* ======================================================================= FMI 2.0 ==== */

/* 2.1.2 */
typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;

#define fmi2True 1
#define fmi2False 0

/* 2.1.3 */
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;

/* 2.1.5 */
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;

/* 4.2.3 */
typedef enum {
    fmi2DoStepStatus,
    fmi2PendingStatus,
    fmi2LastSuccessfulTime,
    fmi2Terminated
} fmi2StatusKind;

/* 2.1.5: the logger is printf-like: `message` is a format, its arguments follow. */
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment componentEnvironment,
                                   fmi2String instanceName, fmi2Status status,
                                   fmi2String category, fmi2String message, ...);
typedef void *(*fmi2CallbackAllocateMemory)(size_t nobj, size_t size);
typedef void (*fmi2CallbackFreeMemory)(void *obj);
typedef void (*fmi2StepFinished)(fmi2ComponentEnvironment componentEnvironment,
                                 fmi2Status status);

typedef struct {
    const fmi2CallbackLogger logger;
    const fmi2CallbackAllocateMemory allocateMemory;
    const fmi2CallbackFreeMemory freeMemory;
    const fmi2StepFinished stepFinished;
    const fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

/* 2.1.4 */
FMI_EXPORT const char *fmi2GetTypesPlatform(void);
FMI_EXPORT const char *fmi2GetVersion(void);
/* 2.1.5 */
FMI_EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn,
                                          size_t nCategories, const fmi2String categories[]);
FMI_EXPORT fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType,
                                         fmi2String fmuGUID, fmi2String fmuResourceLocation,
                                         const fmi2CallbackFunctions *functions,
                                         fmi2Boolean visible, fmi2Boolean loggingOn);
FMI_EXPORT void fmi2FreeInstance(fmi2Component c);
/* 2.1.6 */
FMI_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                                          fmi2Real tolerance, fmi2Real startTime,
                                          fmi2Boolean stopTimeDefined, fmi2Real stopTime);
FMI_EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c);
FMI_EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c);
FMI_EXPORT fmi2Status fmi2Terminate(fmi2Component c);
FMI_EXPORT fmi2Status fmi2Reset(fmi2Component c);
/* 2.1.7 */
FMI_EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                  fmi2Real value[]);
FMI_EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[],
                                     size_t nvr, fmi2Integer value[]);
FMI_EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[],
                                     size_t nvr, fmi2Boolean value[]);
FMI_EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[],
                                    size_t nvr, fmi2String value[]);
FMI_EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                  const fmi2Real value[]);
FMI_EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[],
                                     size_t nvr, const fmi2Integer value[]);
FMI_EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[],
                                     size_t nvr, const fmi2Boolean value[]);
FMI_EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[],
                                    size_t nvr, const fmi2String value[]);
/* 2.1.8 */
FMI_EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate);
FMI_EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate);
FMI_EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate);
FMI_EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate,
                                                 size_t *size);
FMI_EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate,
                                            fmi2Byte serializedState[], size_t size);
FMI_EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c,
                                              const fmi2Byte serializedState[], size_t size,
                                              fmi2FMUstate *FMUstate);
/* 2.1.9 */
FMI_EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c,
                                                   const fmi2ValueReference vUnknown_ref[],
                                                   size_t nUnknown,
                                                   const fmi2ValueReference vKnown_ref[],
                                                   size_t nKnown, const fmi2Real dvKnown[],
                                                   fmi2Real dvUnknown[]);
/* 4.2.1 */
FMI_EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c,
                                                  const fmi2ValueReference vr[], size_t nvr,
                                                  const fmi2Integer order[],
                                                  const fmi2Real value[]);
FMI_EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c,
                                                   const fmi2ValueReference vr[], size_t nvr,
                                                   const fmi2Integer order[], fmi2Real value[]);
/* 4.2.2 */
FMI_EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                                 fmi2Real communicationStepSize,
                                 fmi2Boolean noSetFMUStatePriorToCurrentPoint);
FMI_EXPORT fmi2Status fmi2CancelStep(fmi2Component c);
/* 4.2.3 */
FMI_EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s,
                                    fmi2Status *value);
FMI_EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s,
                                        fmi2Real *value);
FMI_EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s,
                                           fmi2Integer *value);
FMI_EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s,
                                           fmi2Boolean *value);
FMI_EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s,
                                          fmi2String *value);

/* ======================================================================= FMI 3.0 ==== */

/* 2.2.2 */
typedef void *fmi3Instance;
typedef void *fmi3InstanceEnvironment;
typedef void *fmi3FMUState;
typedef uint32_t fmi3ValueReference;
typedef float fmi3Float32;
typedef double fmi3Float64;
typedef int8_t fmi3Int8;
typedef uint8_t fmi3UInt8;
typedef int16_t fmi3Int16;
typedef uint16_t fmi3UInt16;
typedef int32_t fmi3Int32;
typedef uint32_t fmi3UInt32;
typedef int64_t fmi3Int64;
typedef uint64_t fmi3UInt64;
typedef bool fmi3Boolean;
typedef char fmi3Char;
typedef const fmi3Char *fmi3String;
typedef uint8_t fmi3Byte;
typedef const fmi3Byte *fmi3Binary;
typedef bool fmi3Clock;

#define fmi3True true
#define fmi3False false

/* 2.2.3 */
typedef enum { fmi3OK, fmi3Warning, fmi3Discard, fmi3Error, fmi3Fatal } fmi3Status;

/* 2.2.5 */
typedef void (*fmi3LogMessageCallback)(fmi3InstanceEnvironment instanceEnvironment,
                                       fmi3Status status, fmi3String category,
                                       fmi3String message);
typedef void (*fmi3IntermediateUpdateCallback)(
    fmi3InstanceEnvironment instanceEnvironment, fmi3Float64 intermediateUpdateTime,
    fmi3Boolean intermediateVariableSetRequested, fmi3Boolean intermediateVariableGetAllowed,
    fmi3Boolean intermediateStepFinished, fmi3Boolean canReturnEarly,
    fmi3Boolean *earlyReturnRequested, fmi3Float64 *earlyReturnTime);

typedef void (*fmi3ClockUpdateCallback)(fmi3InstanceEnvironment instanceEnvironment);
typedef void (*fmi3LockPreemptionCallback)(void);
typedef void (*fmi3UnlockPreemptionCallback)(void);

/* Variable dependencies (chapter 2) */
typedef enum {
    fmi3Independent,
    fmi3Constant,
    fmi3Fixed,
    fmi3Tunable,
    fmi3Discrete,
    fmi3Dependent
} fmi3DependencyKind;

/* Clocks (chapter 2) */
typedef enum {
    fmi3IntervalNotYetKnown,
    fmi3IntervalUnchanged,
    fmi3IntervalChanged
} fmi3IntervalQualifier;

/* 2.2.4 */
FMI_EXPORT const char *fmi3GetVersion(void);
/* 2.2.5 */
FMI_EXPORT fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn,
                                          size_t nCategories, const fmi3String categories[]);
FMI_EXPORT fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
    fmi3Boolean earlyReturnAllowed, const fmi3ValueReference requiredIntermediateVariables[],
    size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate);
FMI_EXPORT fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName,
                                                      fmi3String instantiationToken,
                                                      fmi3String resourcePath,
                                                      fmi3Boolean visible, fmi3Boolean loggingOn,
                                                      fmi3InstanceEnvironment instanceEnvironment,
                                                      fmi3LogMessageCallback logMessage);
FMI_EXPORT fmi3Instance fmi3InstantiateScheduledExecution(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
    fmi3LockPreemptionCallback lockPreemption, fmi3UnlockPreemptionCallback unlockPreemption);
FMI_EXPORT void fmi3FreeInstance(fmi3Instance instance);
/* 2.2.6 */
FMI_EXPORT fmi3Status fmi3EnterInitializationMode(fmi3Instance instance,
                                                  fmi3Boolean toleranceDefined,
                                                  fmi3Float64 tolerance, fmi3Float64 startTime,
                                                  fmi3Boolean stopTimeDefined,
                                                  fmi3Float64 stopTime);
FMI_EXPORT fmi3Status fmi3ExitInitializationMode(fmi3Instance instance);
FMI_EXPORT fmi3Status fmi3EnterEventMode(fmi3Instance instance);
FMI_EXPORT fmi3Status fmi3Terminate(fmi3Instance instance);
FMI_EXPORT fmi3Status fmi3Reset(fmi3Instance instance);
/* 2.2.7: every getter and setter takes nValues, the number of values (= nvr for scalars). */
#define FMI3_GETSET(T, NAME)                                                                \
    FMI_EXPORT fmi3Status fmi3Get##NAME(fmi3Instance instance,                             \
                                        const fmi3ValueReference valueReferences[],         \
                                        size_t nValueReferences, T values[], size_t nValues); \
    FMI_EXPORT fmi3Status fmi3Set##NAME(fmi3Instance instance,                             \
                                        const fmi3ValueReference valueReferences[],         \
                                        size_t nValueReferences, const T values[],          \
                                        size_t nValues);
FMI3_GETSET(fmi3Float32, Float32)
FMI3_GETSET(fmi3Float64, Float64)
FMI3_GETSET(fmi3Int8, Int8)
FMI3_GETSET(fmi3UInt8, UInt8)
FMI3_GETSET(fmi3Int16, Int16)
FMI3_GETSET(fmi3UInt16, UInt16)
FMI3_GETSET(fmi3Int32, Int32)
FMI3_GETSET(fmi3UInt32, UInt32)
FMI3_GETSET(fmi3Int64, Int64)
FMI3_GETSET(fmi3UInt64, UInt64)
FMI3_GETSET(fmi3Boolean, Boolean)
FMI3_GETSET(fmi3String, String)
#undef FMI3_GETSET
FMI_EXPORT fmi3Status fmi3GetBinary(fmi3Instance instance,
                                    const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, size_t valueSizes[],
                                    fmi3Binary values[], size_t nValues);
FMI_EXPORT fmi3Status fmi3SetBinary(fmi3Instance instance,
                                    const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const size_t valueSizes[],
                                    const fmi3Binary values[], size_t nValues);
FMI_EXPORT fmi3Status fmi3GetClock(fmi3Instance instance,
                                   const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, fmi3Clock values[]);
FMI_EXPORT fmi3Status fmi3SetClock(fmi3Instance instance,
                                   const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, const fmi3Clock values[]);
/* Variable dependencies */
FMI_EXPORT fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance,
                                                          fmi3ValueReference valueReference,
                                                          size_t *nDependencies);
FMI_EXPORT fmi3Status fmi3GetVariableDependencies(fmi3Instance instance,
                                                  fmi3ValueReference dependent,
                                                  size_t elementIndicesOfDependent[],
                                                  fmi3ValueReference independents[],
                                                  size_t elementIndicesOfIndependents[],
                                                  fmi3DependencyKind dependencyKinds[],
                                                  size_t nDependencies);
/* 2.2.9 */
FMI_EXPORT fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState);
FMI_EXPORT fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState);
FMI_EXPORT fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState);
FMI_EXPORT fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState,
                                                 size_t *size);
FMI_EXPORT fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState,
                                            fmi3Byte serializedState[], size_t size);
FMI_EXPORT fmi3Status fmi3DeserializeFMUState(fmi3Instance instance,
                                              const fmi3Byte serializedState[], size_t size,
                                              fmi3FMUState *FMUState);
/* Partial derivatives */
FMI_EXPORT fmi3Status fmi3GetDirectionalDerivative(
    fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
    fmi3Float64 sensitivity[], size_t nSensitivity);
FMI_EXPORT fmi3Status fmi3GetAdjointDerivative(
    fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
    fmi3Float64 sensitivity[], size_t nSensitivity);
/* Configuration Mode */
FMI_EXPORT fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance);
FMI_EXPORT fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance);
/* Clocks: intervals and shifts */
FMI_EXPORT fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance,
                                             const fmi3ValueReference valueReferences[],
                                             size_t nValueReferences, fmi3Float64 intervals[],
                                             fmi3IntervalQualifier qualifiers[]);
FMI_EXPORT fmi3Status fmi3GetIntervalFraction(fmi3Instance instance,
                                              const fmi3ValueReference valueReferences[],
                                              size_t nValueReferences, fmi3UInt64 counters[],
                                              fmi3UInt64 resolutions[],
                                              fmi3IntervalQualifier qualifiers[]);
FMI_EXPORT fmi3Status fmi3GetShiftDecimal(fmi3Instance instance,
                                          const fmi3ValueReference valueReferences[],
                                          size_t nValueReferences, fmi3Float64 shifts[]);
FMI_EXPORT fmi3Status fmi3GetShiftFraction(fmi3Instance instance,
                                           const fmi3ValueReference valueReferences[],
                                           size_t nValueReferences, fmi3UInt64 counters[],
                                           fmi3UInt64 resolutions[]);
FMI_EXPORT fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance,
                                             const fmi3ValueReference valueReferences[],
                                             size_t nValueReferences,
                                             const fmi3Float64 intervals[]);
FMI_EXPORT fmi3Status fmi3SetIntervalFraction(fmi3Instance instance,
                                              const fmi3ValueReference valueReferences[],
                                              size_t nValueReferences,
                                              const fmi3UInt64 counters[],
                                              const fmi3UInt64 resolutions[]);
FMI_EXPORT fmi3Status fmi3SetShiftDecimal(fmi3Instance instance,
                                          const fmi3ValueReference valueReferences[],
                                          size_t nValueReferences, const fmi3Float64 shifts[]);
FMI_EXPORT fmi3Status fmi3SetShiftFraction(fmi3Instance instance,
                                           const fmi3ValueReference valueReferences[],
                                           size_t nValueReferences, const fmi3UInt64 counters[],
                                           const fmi3UInt64 resolutions[]);
/* Discrete states */
FMI_EXPORT fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance);
FMI_EXPORT fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance,
                                               fmi3Boolean *discreteStatesNeedUpdate,
                                               fmi3Boolean *terminateSimulation,
                                               fmi3Boolean *nominalsOfContinuousStatesChanged,
                                               fmi3Boolean *valuesOfContinuousStatesChanged,
                                               fmi3Boolean *nextEventTimeDefined,
                                               fmi3Float64 *nextEventTime);
/* Chapter 3: Model Exchange */
FMI_EXPORT fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance);
FMI_EXPORT fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance,
                                                  fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                                  fmi3Boolean *enterEventMode,
                                                  fmi3Boolean *terminateSimulation);
FMI_EXPORT fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time);
FMI_EXPORT fmi3Status fmi3SetContinuousStates(fmi3Instance instance,
                                              const fmi3Float64 continuousStates[],
                                              size_t nContinuousStates);
FMI_EXPORT fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance,
                                                        fmi3Float64 derivatives[],
                                                        size_t nContinuousStates);
FMI_EXPORT fmi3Status fmi3GetEventIndicators(fmi3Instance instance,
                                             fmi3Float64 eventIndicators[],
                                             size_t nEventIndicators);
FMI_EXPORT fmi3Status fmi3GetContinuousStates(fmi3Instance instance,
                                              fmi3Float64 continuousStates[],
                                              size_t nContinuousStates);
FMI_EXPORT fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance,
                                                        fmi3Float64 nominals[],
                                                        size_t nContinuousStates);
FMI_EXPORT fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance,
                                                     size_t *nEventIndicators);
FMI_EXPORT fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance,
                                                      size_t *nContinuousStates);
/* Chapter 5: Scheduled Execution */
FMI_EXPORT fmi3Status fmi3ActivateModelPartition(fmi3Instance instance,
                                                 fmi3ValueReference clockReference,
                                                 fmi3Float64 activationTime);
/* 4.2 */
FMI_EXPORT fmi3Status fmi3EnterStepMode(fmi3Instance instance);
FMI_EXPORT fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance,
                                               const fmi3ValueReference valueReferences[],
                                               size_t nValueReferences,
                                               const fmi3Int32 orders[], fmi3Float64 values[],
                                               size_t nValues);
FMI_EXPORT fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                                 fmi3Float64 communicationStepSize,
                                 fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                 fmi3Boolean *eventHandlingNeeded,
                                 fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
                                 fmi3Float64 *lastSuccessfulTime);

#endif /* LOCKSTEP_FMI_TYPES_H */
