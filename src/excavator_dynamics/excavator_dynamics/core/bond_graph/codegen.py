"""Numeric code from derived expressions: Python source vectorized over samples, or compiled.

The source is meant to be written to a module and committed (loading it costs nothing, deriving
takes seconds); its lines are as long as the expressions, so such modules are left out of lint.
"""

import math

import numpy
import sympy
from sympy.printing.pycode import PythonCodePrinter


class _ProductPrinter(PythonCodePrinter):
    """Prints squares as products, so that both backends give the same bits.

    x*x is rounded once in numpy and in floats alike; numpy's square and the C library's pow
    can differ in the last bit.
    """

    def _print_Pow(self, expression, rational=False):
        if expression.exp == 2:
            base = self.parenthesize(expression.base, sympy.printing.precedence.PRECEDENCE['Mul'])
            return f'{base}*{base}'
        return super()._print_Pow(expression, rational)


def generate_source(name: str, arguments, outputs, backend: str = 'numpy',
                    docstring: str = 'Evaluate the derived expressions.') -> str:
    """Return Python source of ``name(*groups)`` evaluating ``outputs`` after sympy's cse.

    ``arguments`` is a list of (argument name, symbols it unpacks into). With the numpy backend
    each symbol may be an array of samples and the result is ``(len(outputs), N)``; with the math
    backend every value is a float and the result a list (the allocation-light path).
    """
    printer = _ProductPrinter({'standard': 'python3'})
    module = '_np' if backend == 'numpy' else '_math'

    def code(expression):
        return printer.doprint(expression).replace('math.', f'{module}.')

    replacements, reduced = sympy.cse(list(outputs), symbols=sympy.numbered_symbols('x'),
                                      optimizations='basic')
    signature = ', '.join(argument for argument, _ in arguments)
    body = [f'def {name}({signature}):', f'    """{docstring}"""']
    for argument, symbols in arguments:
        names = ', '.join(str(s) for s in symbols) + (',' if len(symbols) == 1 else '')
        body.append(f'    {names} = {argument}')
    body.extend(f'    {symbol} = {code(expression)}' for symbol, expression in replacements)
    if backend == 'numpy':
        first = arguments[0][1][0]
        body.append(f'    out = _np.empty(({len(reduced)},) + _np.shape({first}))')
        body.extend(f'    out[{row}] = {code(e)}' for row, e in enumerate(reduced))
        body.append('    return out')
    else:
        body.append('    return [' + ', '.join(code(e) for e in reduced) + ']')
    return '\n'.join(body) + '\n'


def compile_numeric(arguments, outputs, backend: str = 'numpy'):
    """Compile :func:`generate_source` into a function (numeric evaluator of ``outputs``)."""
    namespace = {'_np': numpy, '_math': math}
    exec(generate_source('evaluate', arguments, outputs, backend), namespace)
    return namespace['evaluate']
