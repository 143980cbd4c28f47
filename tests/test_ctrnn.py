import numpy as np
import pytest

from hevo.controller.ctrnn import CTRNN, Layout, tau_from_gene


def test_genome_lengths_match_the_paper():
    assert Layout(6, 10, 2).genome_length == 202
    assert Layout(6, 10, 3).genome_length == 213


def test_zero_genome_output_sequence_in_jbotevolver_mode():
    net = CTRNN(Layout(6, 10, 2), np.zeros(202), jbot_compat=True)
    seq = [net.step(np.zeros(6))[0] for _ in range(3)]
    assert seq == pytest.approx([0.5, 0.6225, 0.6508], abs=5e-5)


def test_zero_genome_is_constant_in_textbook_mode():
    net = CTRNN(Layout(6, 10, 2), np.zeros(202), jbot_compat=False)
    for _ in range(5):
        assert net.step(np.ones(6)) == pytest.approx([0.5, 0.5])


def test_tau_mapping_range():
    assert tau_from_gene(-10.0) == pytest.approx(0.1)
    assert tau_from_gene(10.0) == pytest.approx(10**1.5)


def sig(x):
    return 1 / (1 + np.exp(-x))


def test_one_hidden_neuron_by_hand():
    # 1 input, 1 hidden, 2 outputs. Genes: win, whh, b_h, tau-gene, who(2), b_out(2)
    lay = Layout(1, 1, 2)
    win, whh, bh, tg, w0, w1, b0, b1 = 2.0, -1.0, 0.5, 0.0, 3.0, -2.0, 0.1, -0.3
    g = np.array([win, whh, bh, tg, w0, w1, b0, b1])
    assert lay.genome_length == len(g)
    tau = 10 ** (-1 + 2.5 * 10 / 20)
    net = CTRNN(lay, g, jbot_compat=False)
    y, inputs = 0.0, [1.0, 0.5, -1.0]
    for i in inputs:
        y = y + 0.2 / tau * (-y + win * i + whh * sig(y + bh))
        z = sig(y + bh)
        out = net.step(np.array([i]))
        assert out == pytest.approx([sig(w0 * z + b0), sig(w1 * z + b1)], rel=1e-12)
    # JBotEvolver mode accumulates the previous output inside the sigmoid
    net = CTRNN(lay, g, jbot_compat=True)
    y, o = 0.0, np.zeros(2)
    for i in inputs:
        y = y + 0.2 / tau * (-y + win * i + whh * sig(y + bh))
        z = sig(y + bh)
        o = sig(o + np.array([w0 * z + b0, w1 * z + b1]))
        assert net.step(np.array([i])) == pytest.approx(o, rel=1e-12)


def test_decode_gene_order():
    lay = Layout(2, 3, 2)
    g = np.arange(lay.genome_length, dtype=float)
    p = lay.decode(g)
    assert p["w_in"][1, 0] == 2  # i*A + j
    assert p["w_hh"][0, 2] == 6 + 2
    assert list(p["b_h"]) == [15, 16, 17]
    assert p["w_out"][1, 0] == 21 + 3
    assert list(p["b_out"]) == [27, 28]
