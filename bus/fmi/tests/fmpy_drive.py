"""Drives FMUs with FMPy's low-level API, the reference side of lockstep-fmi's comparison test.

Usage: fmpy_drive.py CONFIG.json. CONFIG is a list of cases, each
    {"fmu": path, "t0": bits, "h": bits, "n": steps,
     "starts": [[type, vr, value], ...],         # set before initialisation
     "inputs": [[type, vr], ...],                # set before every doStep
     "input_values": [[value, ...], ...],        # per step k (n rows), one per input
     "outputs": [[type, vr], ...]}
where type is Float64, Int32, Int64, UInt64 or Boolean, a Float64 value (and t0, h) is the
IEEE 754 bit pattern as 16 hex digits, an integer is decimal and a Boolean is 0 or 1.

It makes, per case, the calls lockstep-fmi makes: instantiate (co-simulation, not visible,
logging off), setupExperiment(no tolerance, t0, no stop time) + enterInitializationMode +
exitInitializationMode (FMI 3.0: enterInitializationMode(no tolerance, t0, no stop time) +
exitInitializationMode), then n times: set the inputs, doStep(t0 + k*h, h, True). It prints
"= <case>" and then one line per record (after initialisation, then after every step): the
outputs in the same encoding, separated by spaces.
"""

import json
import shutil
import struct
import sys

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave


def f64(bits):
    return struct.unpack("<d", bytes.fromhex(bits)[::-1])[0]


def bits(x):
    return struct.pack(">d", x).hex()


def decode(kind, value):
    if kind == "Float64":
        return f64(value)
    if kind == "Boolean":
        return int(value) != 0
    return int(value)


def encode(kind, value):
    if kind == "Float64":
        return bits(value)
    if kind == "Boolean":
        return "1" if value else "0"
    return str(int(value))


def accessors(fmu, version):
    if version == 2:
        get = {"Float64": fmu.getReal, "Int32": fmu.getInteger, "Boolean": fmu.getBoolean}
        put = {"Float64": fmu.setReal, "Int32": fmu.setInteger, "Boolean": fmu.setBoolean}
    else:
        get = {"Float64": fmu.getFloat64, "Int32": fmu.getInt32, "Int64": fmu.getInt64,
               "UInt64": fmu.getUInt64, "Boolean": fmu.getBoolean}
        put = {"Float64": fmu.setFloat64, "Int32": fmu.setInt32, "Int64": fmu.setInt64,
               "UInt64": fmu.setUInt64, "Boolean": fmu.setBoolean}
    return get, put


def run(case, out):
    md = read_model_description(case["fmu"])
    version = int(md.fmiVersion.split(".")[0])
    unzipdir = extract(case["fmu"])
    try:
        cls = FMU2Slave if version == 2 else FMU3Slave
        fmu = cls(guid=md.guid, unzipDirectory=unzipdir,
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="fmpy")
        fmu.instantiate(visible=False, loggingOn=False)
        get, put = accessors(fmu, version)
        for kind, vr, value in case["starts"]:
            put[kind]([vr], [decode(kind, value)])
        t0, h = f64(case["t0"]), f64(case["h"])
        if version == 2:
            fmu.setupExperiment(tolerance=None, startTime=t0, stopTime=None)
        fmu.enterInitializationMode(tolerance=None, startTime=t0, stopTime=None) if version == 3 \
            else fmu.enterInitializationMode()
        fmu.exitInitializationMode()

        def record():
            out.append(" ".join(encode(kind, get[kind]([vr])[0]) for kind, vr in case["outputs"]))

        record()
        for k in range(case["n"]):
            for (kind, vr), value in zip(case["inputs"], case["input_values"][k]):
                put[kind]([vr], [decode(kind, value)])
            fmu.doStep(currentCommunicationPoint=t0 + k * h, communicationStepSize=h,
                       noSetFMUStatePriorToCurrentPoint=True)
            record()
        fmu.terminate()
        fmu.freeInstance()
    finally:
        shutil.rmtree(unzipdir, ignore_errors=True)


def main():
    with open(sys.argv[1]) as f:
        cases = json.load(f)
    out = []
    for i, case in enumerate(cases):
        out.append(f"= {i}")
        run(case, out)
    sys.stdout.write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
