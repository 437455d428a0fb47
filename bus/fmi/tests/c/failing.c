/* Failing: a tiny FMI 2.0 co-simulation FMU whose fmi2DoStep fails on request, for the tests
 * of lockstep-fmi (bus/fmi/tests/fmi/bad.rs) and of the bus (a participant that dies).
 *
 * Variables (modelDescription: failing.xml beside this file):
 *   vr 0  time         Real     independent  the current time
 *   vr 1  fail_at      Real     parameter    fmi2DoStep from t fails once t + h > fail_at (default 1e300: never)
 *   vr 2  fail_status  Integer  parameter    the status then returned: 2 fmi2Discard, 3 fmi2Error (default), 4 fmi2Fatal;
 *                                            before returning it, the FMU logs through the logger callback
 *                                            "fmi2DoStep at t=<t> with h=<h>: failing on purpose (fail_at=<fail_at>)"
 *   vr 3  crash        Boolean  parameter    if true, the failing fmi2DoStep instead writes through a NULL pointer
 *                                            (SIGSEGV: the bus's test of a participant process that dies;
 *                                            lockstep-fmi does not handle it and its tests never set it)
 *   vr 4  y            Real     output       the time at the end of the last step
 *
 * Build (binary name = modelIdentifier "Failing"; -DOMIT_DOSTEP leaves fmi2DoStep out, for
 * the missing-function test; fmi_types.h, our own FMI declarations, is beside this file):
 *   cc -shared -fPIC -I bus/fmi/tests/c bus/fmi/tests/c/failing.c \
 *      -o FMU/binaries/linux64/Failing.so
 * and zip FMU/ with failing.xml as modelDescription.xml; build.sh beside this file does
 * that (OUTDIR/2.0/Failing.fmu). */
#include <stdlib.h>
#include <string.h>

#include "fmi_types.h"

typedef struct {
    fmi2CallbackLogger logger;
    fmi2ComponentEnvironment env;
    char *name;
    double time;
    double fail_at;
    int fail_status;
    int crash;
    double y;
} Instance;

static char *copy(const char *s) {
    char *d = (char *)malloc(strlen(s) + 1);
    if (d) strcpy(d, s);
    return d;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn) {
    Instance *inst;
    (void)fmuResourceLocation;
    (void)visible;
    (void)loggingOn;
    if (!functions || !functions->logger) return NULL;
    if (fmuType != fmi2CoSimulation || strcmp(fmuGUID, "{8d3c2f49-failing-fmu-lockstep-fmi}") != 0) {
        functions->logger(functions->componentEnvironment, instanceName, fmi2Error, "logStatusError",
                          "Failing: wrong fmuType or GUID \"%s\"", fmuGUID);
        return NULL;
    }
    inst = (Instance *)calloc(1, sizeof(Instance));
    if (!inst) return NULL;
    inst->logger = functions->logger;
    inst->env = functions->componentEnvironment;
    inst->name = copy(instanceName);
    inst->fail_at = 1e300;
    inst->fail_status = fmi2Error;
    return inst;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *inst = (Instance *)c;
    if (!inst) return;
    free(inst->name);
    free(inst);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    ((Instance *)c)->time = startTime;
    ((Instance *)c)->y = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    Instance *inst = (Instance *)c;
    size_t i;
    for (i = 0; i < nvr; i++) {
        switch (vr[i]) {
        case 0: value[i] = inst->time; break;
        case 1: value[i] = inst->fail_at; break;
        case 4: value[i] = inst->y; break;
        default: return fmi2Error;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    Instance *inst = (Instance *)c;
    size_t i;
    for (i = 0; i < nvr; i++) {
        if (vr[i] != 1) return fmi2Error;
        inst->fail_at = value[i];
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    size_t i;
    for (i = 0; i < nvr; i++) {
        if (vr[i] != 2) return fmi2Error;
        value[i] = ((Instance *)c)->fail_status;
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    size_t i;
    for (i = 0; i < nvr; i++) {
        if (vr[i] != 2) return fmi2Error;
        ((Instance *)c)->fail_status = value[i];
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    size_t i;
    for (i = 0; i < nvr; i++) {
        if (vr[i] != 3) return fmi2Error;
        value[i] = ((Instance *)c)->crash;
    }
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    size_t i;
    for (i = 0; i < nvr; i++) {
        if (vr[i] != 3) return fmi2Error;
        ((Instance *)c)->crash = value[i] != 0;
    }
    return fmi2OK;
}

#ifndef OMIT_DOSTEP
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    Instance *inst = (Instance *)c;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (currentCommunicationPoint + communicationStepSize > inst->fail_at) {
        if (inst->crash) {
            *(volatile int *)NULL = 1; /* on purpose: SIGSEGV, see the header */
        }
        inst->logger(inst->env, inst->name, (fmi2Status)inst->fail_status,
                        "logStatusError",
                        "fmi2DoStep at t=%g with h=%g: failing on purpose (fail_at=%g)",
                        currentCommunicationPoint, communicationStepSize, inst->fail_at);
        return (fmi2Status)inst->fail_status;
    }
    inst->time = currentCommunicationPoint + communicationStepSize;
    inst->y = inst->time;
    return fmi2OK;
}
#endif
