# the physics checks build their beds from case text through the reader (sim::read_tfm_case)
bedmix_globbed_tests(tfm DEPENDS bedmix::tfm bedmix::sim)
