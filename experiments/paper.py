"""The seed paper's published figures that these experiments compare with.

Only what the project's issues and design notes quote from the paper is here; a figure the
paper reports but that we have not got stays out (tables print "n/a"), rather than being
guessed. Success rates are fractions.
"""

# Table 1, DRL-VO's success rate with the global plan: (world, pedestrians) -> rate.
DRL_VO_SUCCESS = {
    ("lobby", 35): 0.65, ("lobby", 55): 0.55,
    ("cumberland", 35): 0.75, ("cumberland", 55): 0.55,
    ("square", 35): 0.80, ("square", 55): 0.80,
}  # fmt: skip
# Table 1, CrowdSurfer's success with the global plan: the paper's cells span this range.
CROWDSURFER_SUCCESS_RANGE = (0.80, 0.90)
# The abstract's headline over DRL-VO: relative gains in success rate and travel time.
HEADLINE = "40 % higher success rate and 6 % shorter travel time than DRL-VO"
# Table 3, Cumberland with 35 pedestrians, success rate.
ABLATION_SUCCESS = {"CrowdSurfer": 0.90, "PRIEST 2 it": 0.20, "PRIEST 10 it": 0.30,
                    "PRIEST 12 it": 0.60}  # fmt: skip
