# Copyright 2026 pm_joint_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""Tables of results as fixed-width Markdown text, the way every command prints them."""
from __future__ import annotations

from typing import Dict, Mapping, Sequence


def cell_text(value: object) -> str:
    """A value as a table cell: 3 significant digits, '-' for none, yes/no."""
    if value is None:
        return '-'
    if isinstance(value, bool):
        return 'yes' if value else 'no'
    if isinstance(value, float):
        return f'{value:.3g}'
    return str(value)


def markdown_table(names: Sequence[str], left: int, rows: Sequence[Sequence[object]]) -> str:
    """A fixed-width Markdown table: the first ``left`` columns flush left, the others right."""
    texts = [[cell_text(v) for v in r] for r in rows]
    widths = [max([12, len(name)] + [len(t[i]) for t in texts]) for i, name in enumerate(names)]

    def line(cells: Sequence[str]) -> str:
        return '| ' + ' | '.join(c.ljust(w) if i < left else c.rjust(w)
                                 for i, (c, w) in enumerate(zip(cells, widths))) + ' |'
    return '\n'.join([line(names), '|' + '|'.join('-' * (w + 2) for w in widths) + '|']
                     + [line(t) for t in texts])


TABLE_COLUMNS = ('rms_e1_ss', 'max_e1_ss', 't_settle_001', 'max_u', 'tv_u_ss',
                 'corr_udl_eta', 'max_u_after_1s', 'zeta', 'diverged_at')


def format_table(rows: Sequence[Dict[str, object]]) -> str:
    """The rows as a fixed-width text table (also valid Markdown); ``gains``: file or preset."""
    return markdown_table(('scenario', 'controller', 'gains') + TABLE_COLUMNS, 3,
                          [[r['scenario'], r['controller'], r.get('gains')]
                           + [r.get(c) for c in TABLE_COLUMNS] for r in rows])


def spread_text(s: Mapping[str, float], digits: int = 3) -> str:
    """A measured spread as 'median (min-max)'."""
    return f"{s['median']:.{digits}g} ({s['min']:.{digits}g}-{s['max']:.{digits}g})"
