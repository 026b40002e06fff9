"""fmpy's reading of FMI 3.0 model descriptions, as one JSON line per file.

Run by tests/read_fmi3.rs with the files as arguments; it builds the same summary from
model_description's reading of each file and compares the two.
"""
import json
import sys

from fmpy.model_description import read_model_description

FLOATS = {'Float64', 'Float32'}
BOOLEAN = {'true': True, '1': True, 'false': False, '0': False}


def value(v, text):
    """A start/min/max/nominal text as the JSON value of its type."""
    if text is None:
        return None
    if v.type in FLOATS:
        return float(text)
    if v.type == 'Boolean':
        return BOOLEAN[text]
    if v.type == 'String':
        return text
    return int(text)


def unit(v):
    if v.unit is not None:
        return v.unit
    return v.declaredType.unit if v.declaredType is not None else None


def variable(v):
    return [v.name, v.valueReference, v.type, v.causality, v.variability, v.initial,
            value(v, v.start), unit(v), v.declaredType.name if v.declaredType else None,
            value(v, v.min), value(v, v.max), value(v, v.nominal) if v.type in FLOATS else None,
            v.derivative.name if v.derivative is not None else None, v.description]


def unknowns(list_):
    return [[u.variable.name,
             None if u.dependencies is None else [d.name for d in u.dependencies],
             u.dependenciesKind] for u in list_]


def experiment(md):
    d = md.defaultExperiment
    if d is None:
        return None
    return [None if x is None else float(x) for x in (d.startTime, d.stopTime, d.tolerance, d.stepSize)]


def summary(md):
    me, cs = md.modelExchange, md.coSimulation
    return {
        'version': md.fmiVersion, 'name': md.modelName, 'token': md.instantiationToken,
        'me': me.modelIdentifier if me else None,
        'me_needs_completed_integrator_step': bool(me.needsCompletedIntegratorStep) if me else None,
        'cs': cs.modelIdentifier if cs else None,
        'cs_flags': [bool(cs.canHandleVariableCommunicationStepSize), bool(cs.hasEventMode),
                     bool(cs.providesIntermediateUpdate), bool(cs.mightReturnEarlyFromDoStep),
                     bool(cs.canReturnEarlyAfterIntermediateUpdate)] if cs else None,
        'cs_fixed_step': None if cs is None or cs.fixedInternalStepSize is None else float(cs.fixedInternalStepSize),
        'experiment': experiment(md),
        'units': [[u.name, [u.baseUnit.kg, u.baseUnit.m, u.baseUnit.s, u.baseUnit.A, u.baseUnit.K,
                            u.baseUnit.mol, u.baseUnit.cd, u.baseUnit.rad,
                            float(u.baseUnit.factor), float(u.baseUnit.offset)] if u.baseUnit else None,
                   [[d.name, float(d.factor), float(d.offset)] for d in u.displayUnits]]
                  for u in md.unitDefinitions],
        'types': [[t.name, t.type, t.unit, [[i.name, int(i.value)] for i in t.items]]
                  for t in md.typeDefinitions],
        'variables': [variable(v) for v in md.modelVariables if v.alias is None],
        # fmpy lists an <Alias> as a variable of its own, after the others
        'aliases': [variable(v) + [v.alias.name, v.displayUnit]
                    for v in md.modelVariables if v.alias is not None],
        'outputs': unknowns(md.outputs),
        'derivatives': unknowns(md.derivatives),
        'initial_unknowns': unknowns(md.initialUnknowns),
        'event_indicators': unknowns(md.eventIndicators),
        'categories': [c.name for c in md.logCategories],
    }


for path in sys.argv[1:]:
    print(json.dumps(summary(read_model_description(path, validate=True))))
